// The URDF's XML read directly (TinyXML, the parser urdfdom itself uses): line numbers
// for every error, the raw numbers urdfdom would silently drop (a NaN mass makes it skip
// the whole inertial), and Drake's actuator data (drake:rotor_inertia, drake:gear_ratio)
// that urdfdom does not keep.
#include <tinyxml.h>

#include <Eigen/Eigenvalues>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/urdf.hpp"

namespace cdcsynth::urdf_detail {

namespace {

std::string g(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const TiXmlElement* e, const std::string& field,
                         const std::string& msg) const {
    throw InputError(path_, e ? e->Row() : 0, field, msg);
  }

  /// Attribute `name` of `e` as a finite number; `fallback` when absent.
  double number(const TiXmlElement* e, const char* name, const std::string& field,
                double fallback) const {
    const char* text = e->Attribute(name);
    if (!text) return fallback;
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(text, &end);
    while (end && (*end == ' ' || *end == '\t')) ++end;
    if (end == text || (end && *end) || errno == ERANGE || !std::isfinite(v))
      fail(e, field + " " + name, "'" + std::string(text) + "' is not a finite number");
    return v;
  }
  double non_negative(const TiXmlElement* e, const char* name, const std::string& field,
                      double fallback, const char* unit) const {
    const double v = number(e, name, field, fallback);
    if (v < 0) fail(e, field + " " + name, g(v) + " " + unit + " is negative; it must be >= 0");
    return v;
  }

  /// The rpy attribute of `e`'s <origin> as three numbers (zero when absent); a malformed one
  /// is left to urdfdom's error.
  static Vec3 origin_rpy(const TiXmlElement* e) {
    const TiXmlElement* o = e ? e->FirstChildElement("origin") : nullptr;
    const char* text = o ? o->Attribute("rpy") : nullptr;
    Vec3 v = Vec3::Zero();
    if (!text) return v;
    std::istringstream in(text);
    for (int i = 0; i < 3 && in >> v[i]; ++i) {
    }
    return v;
  }

  void link(const TiXmlElement* e, const std::string& name, XmlLink& out) const {
    const TiXmlElement* in = e->FirstChildElement("inertial");
    if (!in) return;
    out.inertial_line = in->Row();
    out.inertial_rpy = origin_rpy(in);
    const std::string where = "link '" + name + "' inertial";
    const TiXmlElement* mass = in->FirstChildElement("mass");
    if (!mass) fail(in, where, "has no <mass value=\"...\"/> (kg)");
    if (!mass->Attribute("value")) fail(mass, where + " mass", "has no value attribute (kg)");
    non_negative(mass, "value", where + " mass", 0.0, "kg");
    const TiXmlElement* ie = in->FirstChildElement("inertia");
    if (!ie) return;  // urdfdom reads a missing inertia as zero
    const std::string f = where + " inertia";
    const double ixx = number(ie, "ixx", f, 0), iyy = number(ie, "iyy", f, 0),
                 izz = number(ie, "izz", f, 0), ixy = number(ie, "ixy", f, 0),
                 ixz = number(ie, "ixz", f, 0), iyz = number(ie, "iyz", f, 0);
    Mat3 I;
    I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    const std::string bad = inertia_problem(I);
    if (!bad.empty()) fail(ie, f, bad);
  }

  void joint(const TiXmlElement* e, const std::string& name, XmlJoint& out) const {
    const std::string where = "joint '" + name + "'";
    out.origin_rpy = origin_rpy(e);
    if (const TiXmlElement* m = e->FirstChildElement("mimic")) out.mimic_line = m->Row();
    if (const TiXmlElement* l = e->FirstChildElement("limit")) {
      const double lo = number(l, "lower", where + " limit", 0.0);
      const double hi = number(l, "upper", where + " limit", 0.0);
      if (lo > hi)
        fail(l, where + " limit", "lower " + g(lo) + " > upper " + g(hi) +
                                      "; the limits must satisfy lower <= upper");
      non_negative(l, "effort", where + " limit", 0.0, "N m");
      non_negative(l, "velocity", where + " limit", 0.0, "rad/s");
    }
    if (const TiXmlElement* d = e->FirstChildElement("dynamics")) {
      non_negative(d, "damping", where + " dynamics", 0.0, "N m s/rad");
      non_negative(d, "friction", where + " dynamics", 0.0, "N m");
    }
  }

  /// <transmission><joint name="J"/>...<actuator>...<drake:rotor_inertia value/>
  /// <drake:gear_ratio value/></actuator></transmission>; the prefix may be any.
  void transmission(const TiXmlElement* t, XmlIndex& index) const {
    const TiXmlElement* je = t->FirstChildElement("joint");
    if (!je || !je->Attribute("name")) return;
    XmlJoint* j = nullptr;
    for (auto& [n, x] : index.joints)
      if (n == je->Attribute("name")) j = &x;
    if (!j) return;
    const std::string where = std::string("transmission '") +
                              (t->Attribute("name") ? t->Attribute("name") : "") + "'";
    for (const TiXmlElement* a = t->FirstChildElement(); a; a = a->NextSiblingElement())
      for (const TiXmlElement* x = a->FirstChildElement(); x; x = x->NextSiblingElement()) {
        const std::string tag = x->ValueStr();
        const std::string local = tag.substr(tag.find(':') == std::string::npos ? 0 : tag.find(':') + 1);
        if (tag.find(':') == std::string::npos) continue;  // only namespaced extensions
        if (local == "rotor_inertia") {
          j->rotor_inertia = non_negative(x, "value", where + " " + tag, 0.0, "kg m^2");
          j->has_rotor = true;
        } else if (local == "gear_ratio") {
          j->gear_ratio = number(x, "value", where + " " + tag, 1.0);
          if (j->gear_ratio == 0.0) fail(x, where + " " + tag, "a gear ratio must not be 0");
        }
      }
  }

 private:
  std::string path_;
};

/// The kinematic structure must be a tree before urdfdom sees it: urdfdom 3.0 builds its
/// link tree from shared pointers, and a link with two parent joints (a loop) leaves a
/// reference cycle that is never freed (found by fuzz_urdf), besides a model that is not a
/// serial chain. Checked here: unique link and joint names, each joint's parent and child
/// named and existing, a link the child of at most one joint, no joint whose child is its
/// parent, and no closed loop (following parents from any link ends at a root).
void check_tree(const TiXmlElement* robot, const std::string& path) {
  auto fail = [&](const TiXmlElement* e, const std::string& field, const std::string& msg) {
    throw InputError(path, e->Row(), field, msg);
  };
  std::map<std::string, int> links;  // name -> line
  for (const TiXmlElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link")) {
    const char* name = e->Attribute("name");
    if (!name || !*name) fail(e, "link", "has no name; every <link> needs name=\"...\"");
    if (!links.emplace(name, e->Row()).second)
      fail(e, std::string("link '") + name + "'",
           "is defined twice (first at line " + std::to_string(links[name]) +
               "); link names must be unique");
  }
  std::map<std::string, int> joints;
  std::map<std::string, std::pair<std::string, std::string>> parent_of;  // child -> (parent, joint)
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    const char* jn = e->Attribute("name");
    if (!jn || !*jn) fail(e, "joint", "has no name; every <joint> needs name=\"...\"");
    const std::string where = std::string("joint '") + jn + "'";
    if (!joints.emplace(jn, e->Row()).second)
      fail(e, where, "is defined twice (first at line " + std::to_string(joints[jn]) +
                         "); joint names must be unique");
    auto end = [&](const char* tag) {
      const TiXmlElement* x = e->FirstChildElement(tag);
      const char* l = x ? x->Attribute("link") : nullptr;
      if (!l || !*l) fail(x ? x : e, where + " " + tag, std::string("has no <") + tag + " link=\"...\"/>");
      if (!links.count(l))
        fail(x, where + " " + tag, std::string("names link '") + l + "', which the file does not define");
      return std::string(l);
    };
    const std::string parent = end("parent"), child = end("child");
    if (parent == child)
      fail(e, where, "has link '" + parent + "' as both parent and child");
    const auto [it, fresh] = parent_of.emplace(child, std::make_pair(parent, std::string(jn)));
    if (!fresh)
      fail(e->FirstChildElement("child"), where + " child",
           "link '" + child + "' is already the child of joint '" + it->second.second +
               "'; each link has at most one parent joint (a URDF is a tree: closed chains are not supported)");
  }
  for (const auto& [start, unused] : parent_of) {
    std::string l = start;
    for (std::size_t steps = 0; parent_of.count(l); ++steps) {
      if (steps > parent_of.size()) {
        const auto& [p, j] = parent_of.at(start);
        throw InputError(path, joints.at(j), "joint '" + j + "'",
                         "closes a loop through link '" + start + "' (parent '" + p +
                             "'); a URDF is a tree: closed chains are not supported");
      }
      l = parent_of.at(l).first;
    }
  }
}

/// The bytes TinyXML 2.6 (ours and urdfdom's parser) cannot read safely, refused before it
/// parses them. It reads a byte 0xC0-0xF4 as the start of a UTF-8 character of 2-4 bytes and
/// steps over that many without looking: with the character cut short (a Latin-1 byte, or a
/// file cut in the middle of one) it swallowed the next characters, and at the end of the text
/// it stepped past the terminating zero and read beyond the buffer (a heap overflow found by
/// fuzz_urdf). A zero byte ended the text for TinyXML, which silently ignored the rest. A stray
/// continuation byte (0x80-0xBF) is read as one character and stays allowed.
void check_bytes(const std::string& text, const std::string& path) {
  int line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') ++line;
    if (c == 0)
      throw InputError(path, line, "XML", "a zero byte: XML text cannot contain one (is this a binary file?)");
    const std::size_t n = c >= 0xF0 && c <= 0xF4 ? 4 : c >= 0xE0 && c < 0xF0 ? 3 : c >= 0xC0 && c < 0xE0 ? 2 : 1;
    for (std::size_t k = 1; k < n; ++k) {
      const auto d = i + k < text.size() ? static_cast<unsigned char>(text[i + k]) : 0u;
      if (d < 0x80 || d > 0xBF) {
        std::ostringstream o;
        o << "byte 0x" << std::hex << std::uppercase << static_cast<unsigned>(c) << std::dec
          << " starts a " << n << "-byte UTF-8 character that the file "
          << (i + k < text.size() ? "does not complete" : "ends before completing")
          << ": a URDF is UTF-8 text (a Latin-1 file can be converted with iconv -f ISO-8859-1 -t UTF-8)";
        throw InputError(path, line, "XML", o.str());
      }
    }
  }
}

/// No '%' in an attribute value urdfdom may print: urdfdom 3.0 passes some messages built
/// from the file's text to console_bridge as the printf format itself (link.cpp: a material's
/// name, an unparsable radius, length, mass or vector; pose.cpp: an unparsable xyz or rpy;
/// model.cpp: the version), so a value like "%s%n" made it read and write through arguments
/// that were never passed: a crash (found by fuzz_urdf), or worse. Only a mesh's or texture's
/// `filename` is stored and never printed, so a URL-escaped "%20" there stays allowed.
/// TinyXML's visitor walks the elements in document order, so the first offending attribute is
/// the one named (its recursion is no deeper than the parse's own).
class FormatTextCheck : public TiXmlVisitor {
 public:
  explicit FormatTextCheck(const std::string& path) : path_(path) {}
  bool VisitEnter(const TiXmlElement& e, const TiXmlAttribute* first) override {
    for (const TiXmlAttribute* a = first; a; a = a->Next()) {
      const std::string name = a->Name();
      if (name == "filename" || !std::strchr(a->Value(), '%')) continue;
      throw InputError(path_, a->Row() > 0 ? a->Row() : e.Row(), "<" + std::string(e.Value()) + "> " + name,
                       "'" + std::string(a->Value()) +
                           "' contains '%', which is not allowed in a URDF attribute here: urdfdom 3.0 "
                           "prints such values as printf formats, so a '%' can crash it (only a "
                           "mesh's or texture's filename may contain one)");
    }
    return true;
  }

 private:
  const std::string& path_;
};

}  // namespace

const XmlLink* XmlIndex::link(const std::string& name) const {
  for (const auto& [n, x] : links)
    if (n == name) return &x;
  return nullptr;
}

const XmlJoint* XmlIndex::joint(const std::string& name) const {
  for (const auto& [n, x] : joints)
    if (n == name) return &x;
  return nullptr;
}

std::string inertia_problem(const Mat3& I) {
  Eigen::SelfAdjointEigenSolver<Mat3> es(I, Eigen::EigenvaluesOnly);
  const Vec3 l = es.eigenvalues();  // ascending
  const double tol = 1e-9 * std::abs(I.trace()) + 1e-15;
  std::ostringstream o;
  o << "principal moments " << g(l[0]) << ", " << g(l[1]) << ", " << g(l[2]) << " kg m^2";
  if (l[0] < -tol)
    return "is not positive semi-definite (" + o.str() +
           "); an inertia about the centre of mass has eigenvalues >= 0";
  if (l[2] > l[0] + l[1] + tol)
    return "breaks the triangle inequality (" + o.str() + ": the largest exceeds the sum of "
           "the other two by " + g(l[2] - l[0] - l[1]) + " kg m^2); no rigid body has such an inertia";
  return "";
}

XmlIndex read_urdf_xml(const std::string& text, const std::string& path) {
  check_bytes(text, path);
  TiXmlDocument doc;
  doc.Parse(text.c_str(), nullptr, TIXML_ENCODING_UTF8);
  if (doc.Error())
    throw InputError(path, doc.ErrorRow(), "XML", std::string(doc.ErrorDesc()) +
                                                      " (the file is not well-formed XML)");
  const TiXmlElement* robot = doc.RootElement();
  if (!robot || robot->ValueStr() != "robot")
    throw InputError(path, robot ? robot->Row() : 1, "XML",
                     "the root element must be <robot>");
  FormatTextCheck format_text(path);
  robot->Accept(&format_text);
  Reader rd(path);
  XmlIndex index;
  for (const TiXmlElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link")) {
    const std::string name = e->Attribute("name") ? e->Attribute("name") : "";
    XmlLink l;
    l.line = e->Row();
    rd.link(e, name, l);
    index.links.emplace_back(name, l);
  }
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    const std::string name = e->Attribute("name") ? e->Attribute("name") : "";
    XmlJoint j;
    j.line = e->Row();
    rd.joint(e, name, j);
    index.joints.emplace_back(name, j);
  }
  for (const TiXmlElement* t = robot->FirstChildElement("transmission"); t;
       t = t->NextSiblingElement("transmission"))
    rd.transmission(t, index);
  check_tree(robot, path);
  return index;
}

}  // namespace cdcsynth::urdf_detail

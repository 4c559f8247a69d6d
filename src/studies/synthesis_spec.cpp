// `synth --write-spec`: the spec's own text with its top-level `gains:` block (and, when
// they changed, `sampling:` and `uncertainty:`) replaced by one-line flow maps. Every other
// line, comments included, is kept, so the header that says where the numbers come from
// survives. Numbers are written in their shortest round-trip form, so load_spec of the
// result gives exactly the synthesized doubles.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "cdcsynth/studies/synthesis.hpp"
#include "cdcsynth/io/errors.hpp"

namespace cdcsynth {
namespace {

std::string exact(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string vector_text(const VecN& v) {
  if (v.size() > 0 && (v.array() == v[0]).all()) return exact(v[0]);
  std::string s = "[";
  for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + exact(v[i]);
  return s + "]";
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream ss(text);
  for (std::string line; std::getline(ss, line);) lines.push_back(line);
  return lines;
}

// The line range [first, last) of each top-level key; trailing blank lines and column-0
// comments belong to what follows.
struct Block {
  std::string key;
  size_t first = 0, last = 0;
};

std::vector<Block> top_level_blocks(const YAML::Node& root, const std::vector<std::string>& lines) {
  std::vector<Block> blocks;
  for (auto it = root.begin(); it != root.end(); ++it)
    blocks.push_back({it->first.as<std::string>(), static_cast<size_t>(it->first.Mark().line), 0});
  std::sort(blocks.begin(), blocks.end(), [](const Block& a, const Block& b) { return a.first < b.first; });
  for (size_t k = 0; k < blocks.size(); ++k) {
    size_t end = k + 1 < blocks.size() ? blocks[k + 1].first : lines.size();
    while (end > blocks[k].first + 1) {
      const std::string& l = lines[end - 1];
      const bool blank = l.find_first_not_of(" \t\r") == std::string::npos;
      if (!blank && l[0] != '#') break;
      --end;
    }
    blocks[k].last = end;
  }
  return blocks;
}

// One-line flow form of a node (scalars as written; ~ for null).
std::string flow(const YAML::Node& node) {
  if (!node || node.IsNull()) return "~";
  if (node.IsScalar()) return node.Scalar();
  std::string s = node.IsSequence() ? "[" : "{";
  bool first = true;
  for (auto it = node.begin(); it != node.end(); ++it, first = false) {
    if (!first) s += ", ";
    s += node.IsSequence() ? flow(*it) : it->first.Scalar() + ": " + flow(it->second);
  }
  return s + (node.IsSequence() ? "]" : "}");
}

// Rewrites a relative path (relative to the spec's folder) relative to the output's folder.
void rebase(YAML::Node node, const std::string& key, const std::filesystem::path& from, const std::filesystem::path& to,
            bool& changed) {
  if (!node || !node.IsMap() || !node[key] || !node[key].IsScalar()) return;
  const std::filesystem::path p = node[key].as<std::string>();
  if (p.is_absolute()) return;
  const std::filesystem::path target = std::filesystem::weakly_canonical(from / p);
  const std::string rel = std::filesystem::relative(target, std::filesystem::weakly_canonical(to)).string();
  if (rel != p.string()) node[key] = rel, changed = true;
}

}  // namespace

std::string spec_with_gains(const std::string& text, const std::string& spec_path, const std::string& out_path,
                            const Spec& spec, const ProposedGains& g, const std::vector<double>& tbeta,
                            const std::string& header) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(spec_path, e.mark.line + 1, "yaml", e.msg);
  }
  std::vector<std::string> lines = split_lines(text);
  std::vector<std::pair<std::string, std::string>> replace;  // key -> new one-line text

  replace.push_back({"gains", "gains: {kv: " + vector_text(g.kv) + ", kp: " + vector_text(g.kp) + ", ks: " + exact(g.ks) +
                                  ", ko: " + exact(g.ko) + ", gamma: " + exact(g.gamma) + ", delta: " + exact(g.delta) + "}"});
  if (tbeta != spec.sampling.tbeta) {
    std::string tb = "[";
    for (size_t i = 0; i < tbeta.size(); ++i) tb += (i ? ", " : "") + exact(tbeta[i]);
    replace.push_back({"sampling", "sampling: {talpha: " + exact(spec.sampling.talpha) + ", tbeta: " + tb +
                                       "], substeps: " + std::to_string(spec.sampling.substeps) + "}"});
  }
  YAML::Node unc = root["uncertainty"] ? YAML::Clone(root["uncertainty"]) : YAML::Node(YAML::NodeType::Map);
  bool unc_changed = false;
  if (spec.uncertainty.payload_min != 0 || spec.uncertainty.payload_max != 0 || root["uncertainty"]) {
    const double lo = unc["payload"] && unc["payload"].IsSequence() ? unc["payload"][0].as<double>() : 0.0;
    const double hi = unc["payload"] ? (unc["payload"].IsSequence() ? unc["payload"][1].as<double>() : unc["payload"].as<double>()) : 0.0;
    if (lo != spec.uncertainty.payload_min || hi != spec.uncertainty.payload_max) {
      YAML::Node p(YAML::NodeType::Sequence);
      p.push_back(exact(spec.uncertainty.payload_min));
      p.push_back(exact(spec.uncertainty.payload_max));
      unc["payload"] = p;
      unc_changed = true;
    }
  }
  if (unc_changed) replace.push_back({"uncertainty", "uncertainty: " + flow(unc)});
  const std::filesystem::path from = std::filesystem::absolute(spec_path).parent_path();
  const std::filesystem::path to = std::filesystem::absolute(out_path).parent_path();
  for (const char* key : {"robot", "trajectory"}) {
    YAML::Node n = root[key] ? YAML::Clone(root[key]) : YAML::Node();
    bool changed = false;
    rebase(n, key == std::string("robot") ? "urdf" : "file", from, to, changed);
    if (changed) replace.push_back({key, std::string(key) + ": " + flow(n)});
  }

  // Replace from the last block up so that earlier line numbers stay valid.
  std::vector<Block> blocks = top_level_blocks(root, lines);
  std::sort(blocks.begin(), blocks.end(), [](const Block& a, const Block& b) { return a.first > b.first; });
  for (const Block& b : blocks)
    for (const auto& [key, line] : replace)
      if (b.key == key) {
        lines.erase(lines.begin() + b.first, lines.begin() + b.last);
        lines.insert(lines.begin() + b.first, line);
      }
  for (const auto& [key, line] : replace)
    if (!root[key]) lines.push_back(line);

  std::string out;
  std::stringstream hs(header);
  for (std::string l; std::getline(hs, l);) out += "# " + l + "\n";
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

}  // namespace cdcsynth

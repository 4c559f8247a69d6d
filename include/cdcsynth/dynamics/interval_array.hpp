#pragma once
// A fixed array of intervals stored as two arrays of doubles (lower ends, upper ends), for
// the gradients and Hessians of FirstOrder and SecondOrder. Loops over one array of lower
// ends and one of upper ends vectorise (an array of Interval structs, lo and hi interleaved,
// did not: measured on FirstOrder<16>'s product, 14.6 ns against 6.2 ns). Element access
// keeps the Interval interface: a[k] is an Interval when a is const, else a reference
// object that reads and writes both ends.
#include "cdcsynth/dynamics/interval.hpp"

namespace cdcsynth {

/// A tag: construct without zeroing, for results whose every entry is written next.
struct NoInit {};

template <int N>
struct IntervalArray {
  double lo[N];
  double hi[N];
  IntervalArray() : lo{}, hi{} {}  // every entry exactly 0
  explicit IntervalArray(NoInit) {}

  class Ref {
   public:
    Ref(double& l, double& h) : l_(l), h_(h) {}
    Ref(const Ref&) = default;
    operator Interval() const { return {l_, h_}; }  // NOLINT: reads as an Interval
    Ref& operator=(const Interval& x) {
      l_ = x.lo, h_ = x.hi;
      return *this;
    }
    Ref& operator=(const Ref& o) { return *this = Interval(o); }
    Interval get() const { return {l_, h_}; }
    double mid() const { return get().mid(); }
    double rad() const { return get().rad(); }
    double mag() const { return get().mag(); }
    double mig() const { return get().mig(); }
    double width() const { return get().width(); }
    bool contains(double x) const { return get().contains(x); }
    bool finite() const { return get().finite(); }
    // Two references (Interval's own operators take a Ref and an Interval by conversion).
    friend Interval operator+(const Ref& a, const Ref& b) { return a.get() + b.get(); }
    friend Interval operator-(const Ref& a, const Ref& b) { return a.get() - b.get(); }
    friend Interval operator*(const Ref& a, const Ref& b) { return a.get() * b.get(); }
    friend Interval operator/(const Ref& a, const Ref& b) { return a.get() / b.get(); }
    friend Interval operator-(const Ref& a) { return -a.get(); }

   private:
    double& l_;
    double& h_;
  };

  Interval operator[](int i) const { return {lo[i], hi[i]}; }
  Ref operator[](int i) { return Ref(lo[i], hi[i]); }
  static constexpr int size() { return N; }
};

namespace interval_detail {
// The products and quotient of interval.hpp on separate ends, for loops over IntervalArray:
// the same operations in the same order, so the same results to the bit.
inline void mul(double al, double ah, double bl, double bh, double& l, double& h) {
  const double p1 = al * bl, p2 = al * bh, p3 = ah * bl, p4 = ah * bh;
  l = down(std::min(std::min(p1, p2), std::min(p3, p4)));
  h = up(std::max(std::max(p1, p2), std::max(p3, p4)));
}
inline void add(double al, double ah, double bl, double bh, double& l, double& h) {
  l = down(al + bl);
  h = up(ah + bh);
}
inline void sub(double al, double ah, double bl, double bh, double& l, double& h) {
  l = down(al - bh);
  h = up(ah - bl);
}
/// a / b for b not containing 0 (the caller checks; Interval's operator/ gives the whole line
/// otherwise).
inline void div(double al, double ah, double bl, double bh, double& l, double& h) {
  const double p1 = al / bl, p2 = al / bh, p3 = ah / bl, p4 = ah / bh;
  l = down(std::min(std::min(p1, p2), std::min(p3, p4)));
  h = up(std::max(std::max(p1, p2), std::max(p3, p4)));
}
}  // namespace interval_detail

}  // namespace cdcsynth

#pragma once
// Search windows for the optimize and nlp tests.

#include "massx/optimize.hpp"

#include <random>

namespace massx::test {

/// A window without speed or separation bounds.
inline SearchWindow window(double te_lo, double te_hi, double flight_lo, double flight_hi) {
    SearchWindow w;
    w.te_lo = te_lo;
    w.te_hi = te_hi;
    w.flight_lo = flight_lo;
    w.flight_hi = flight_hi;
    return w;
}

/// A random window about the epoch: t_e over 0.2..1 period starting within half a period of
/// it, flights from min_flight + 0..0.2 T over 0.3..1.2 periods (T the period).
inline SearchWindow random_window(std::mt19937& rng, double epoch, double T, double min_flight) {
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    SearchWindow w;
    w.te_lo = epoch + T * (uni(rng) - 0.5);
    w.te_hi = w.te_lo + T * (0.2 + 0.8 * uni(rng));
    w.flight_lo = T * 0.2 * uni(rng) + min_flight;
    w.flight_hi = w.flight_lo + T * (0.3 + 0.9 * uni(rng));
    return w;
}

} // namespace massx::test

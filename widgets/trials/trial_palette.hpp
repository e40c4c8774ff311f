#pragma once
// The colour of the n-th selected trial in every Trials plot (the same trial has the same colour in
// the overlay, the gait-cycle view and the bar chart).
#include <QColor>
#include <array>
#include <cstddef>

namespace rrf::gui {

inline QColor trialColor(std::size_t n) {
  // Tableau 10: distinguishable, also for the common colour-vision deficiencies in the first few.
  static constexpr std::array<unsigned, 10> kRgb{0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd,
                                                 0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22, 0x17becf};
  return QColor::fromRgb(kRgb[n % kRgb.size()]);
}

}  // namespace rrf::gui

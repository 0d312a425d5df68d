// The 1σ of an encoder sighting, as a sighting is made: the operator's aim at the mark, the encoder's
// random noise averaged over the N readings taken, and the encoder's count, whose rounding does not
// average down when the head stands still and every reading is the same count (docs/solve.md, "The
// sighting σ"). One statement of the model for the solver's inputs, the drift check and the TRACK.
#pragma once

#include <algorithm>
#include <cmath>

namespace fieldtrack::calib {

/// \brief The parts of a sighting's σ, each per axis (radians).
struct SightingSigma {
  double aim_rad = 0.0;      ///< centring the line of sight on the mark: once per sighting
  double encoder_rad = 0.0;  ///< random noise of one encoder reading
  double quantum_rad = 0.0;  ///< one count of the encoder (0.01° Pelco-D); 0 when unknown

  /// σ² = σ_aim² + σ_encoder²/N + q²/12 for the mean of \p n readings (n < 1 counts as 1). The
  /// rounding term is not divided by N: a still head gives N equal counts.
  double of_average(int n) const {
    const double readings = static_cast<double>(std::max(n, 1));
    return std::sqrt(aim_rad * aim_rad + encoder_rad * encoder_rad / readings +
                     quantum_rad * quantum_rad / 12.0);
  }

  /// One instantaneous reading, as the live path uses it: sqrt(σ_encoder² + q²/12), no aim term.
  double of_reading() const {
    return std::sqrt(encoder_rad * encoder_rad + quantum_rad * quantum_rad / 12.0);
  }
};

}  // namespace fieldtrack::calib

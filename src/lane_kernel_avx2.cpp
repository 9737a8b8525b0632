// Compiled with -mavx2 (and without -mfma, which -ffp-contract=off makes moot
// anyway): four lanes per batch. Called only where the processor has AVX2.
#include "lane_kernel.hpp"

namespace supercav::detail {

std::unique_ptr<LaneKernel> make_avx2_kernel(const Plant& plant, const ControllerSetup& setup,
                                             const LaneDoubles& nominal_gap, double dt) {
  return std::make_unique<BatchLaneKernel<BatchOf<xsimd::avx2>>>(plant, setup, nominal_gap, dt);
}

}  // namespace supercav::detail

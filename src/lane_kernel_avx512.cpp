// Compiled with -mavx512f: eight lanes per batch. Called only where the
// processor has AVX-512F.
#include "lane_kernel.hpp"

namespace supercav::detail {

std::unique_ptr<LaneKernel> make_avx512_kernel(const Plant& plant, const ControllerSetup& setup,
                                               const LaneDoubles& nominal_gap, double dt) {
  return std::make_unique<BatchLaneKernel<BatchOf<xsimd::avx512f>>>(plant, setup, nominal_gap, dt);
}

}  // namespace supercav::detail

// Compiled with -mavx2 (and without -mfma, which -ffp-contract=off makes moot
// anyway): four lanes per batch. Called only where the processor has AVX2.
#include "lane_kernel.hpp"

namespace supercav::detail {

std::unique_ptr<LaneKernel> make_avx2_kernel(const LaneKernelSetup& setup) {
  return std::make_unique<BatchLaneKernel<BatchOf<xsimd::avx2>>>(setup);
}

}  // namespace supercav::detail

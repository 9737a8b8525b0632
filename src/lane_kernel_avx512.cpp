// Compiled with -mavx512f: eight lanes per batch. Called only where the
// processor has AVX-512F.
#include "lane_kernel.hpp"

namespace supercav::detail {

std::unique_ptr<LaneKernel> make_avx512_kernel(const LaneKernelSetup& setup) {
  return std::make_unique<BatchLaneKernel<BatchOf<xsimd::avx512f>>>(setup);
}

}  // namespace supercav::detail

// The chain-pack kernels with 4 lanes, built with AVX2 (no FMA: CMakeLists.txt).
#include "sim/pack/chain_pack.hpp"

#if defined(LOOPSIM_PACK_AVX2)
#include "sim/pack/chain_pack_kernels.hpp"

namespace loopsim {
const PackKernels<3>* pack_kernels_avx2_3() { return kernels<3, 4>(PackIsa::Avx2); }
const PackKernels<6>* pack_kernels_avx2_6() { return kernels<6, 4>(PackIsa::Avx2); }
const PackKernels<6>* pack_kernels_avx2_6_rows() { return kernels_with_rows<6, 4>(PackIsa::Avx2); }
}  // namespace loopsim
#endif

// The chain-pack kernels with 8 lanes, built with AVX-512F (no FMA
// contraction: CMakeLists.txt). The planar mechanisms' 3 chains take the AVX2
// kernels' 4 lanes instead (chain_pack.cpp).
#include "sim/pack/chain_pack.hpp"

#if defined(LOOPSIM_PACK_AVX512)
#include "sim/pack/chain_pack_kernels.hpp"

namespace loopsim {
const PackKernels<6>* pack_kernels_avx512_6() { return kernels<6, 8>(PackIsa::Avx512); }
const PackKernels<6>* pack_kernels_avx512_6_rows() { return kernels_with_rows<6, 8>(PackIsa::Avx512); }
}  // namespace loopsim
#endif

// The chains of a mechanism side by side in SIMD lanes (structure of arrays).
//
// Every chain of a fully parallel mechanism runs the same per-chain stages
// (frames, [rG_phi^u] and its inverse, H, [rI*], rC: eqs 1-5 and 34-36).
// When the mechanism file's chains are alike (the same joint types and axes,
// the same bodies on the same links: checked at model build, never by name)
// those stages run on W chains at once, one chain per lane of a vector
// register, through the very same generic code with a lane scalar
// (lanes.hpp): each lane's bits are the ones the one-chain code gives.
//
// The kernels are compiled once per instruction set (chain_pack_avx2.cpp:
// 4 lanes, chain_pack_avx512.cpp: 8 lanes) and picked at run time from what
// the CPU has; the front ends let LOOPSIM_SIMD=off|avx2|avx512 override it. Without any, or when
// the chains differ, the stages run one chain at a time as before.
// forward_dynamics.hpp uses them for ICTM (packed_terms), loop_closure.hpp
// for the projection's Newton steps chain by chain.
#pragma once

#include "sim/model/chain_kernels.hpp"

namespace loopsim {

// The kernels for isa, or nullptr (Off, or the CPU lacks it).
template <int N> const PackKernels<N>* pack_kernels(PackIsa isa);
// The 6-chain kernels of exactly isa with the row kernels set, also where
// forward dynamics does not use them (AVX2, where two registers per row are
// slower than the double code), so that their arithmetic is tested on any
// x86-64; nullptr where the CPU lacks isa.
const PackKernels<6>* pack_kernels_with_rows(PackIsa isa);
// The widest instruction set this CPU has.
PackIsa widest_pack_isa();
const char* pack_isa_name(PackIsa isa);
// "off", "avx2" or "avx512" (the widest this CPU has, at most that) into isa;
// false for any other word. The front ends read LOOPSIM_SIMD with it.
bool parse_pack_isa(const char* word, PackIsa& isa);

}  // namespace loopsim

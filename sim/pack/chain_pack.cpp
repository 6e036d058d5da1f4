#include "sim/pack/chain_pack.hpp"

#include "sim/model/data.hpp"

#include <string>

namespace loopsim {

#if defined(LOOPSIM_PACK_AVX2)
const PackKernels<3>* pack_kernels_avx2_3();
const PackKernels<6>* pack_kernels_avx2_6();
const PackKernels<6>* pack_kernels_avx2_6_rows();
#endif
#if defined(LOOPSIM_PACK_AVX512)
const PackKernels<6>* pack_kernels_avx512_6();
const PackKernels<6>* pack_kernels_avx512_6_rows();
#endif

namespace {
bool cpu_has(PackIsa isa) {
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
  switch (isa) {
    case PackIsa::Avx2: return __builtin_cpu_supports("avx2");
    case PackIsa::Avx512: return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2");
    case PackIsa::Off: return true;
  }
#endif
  (void)isa;
  return false;
}
// Kernels built with the layout of Model and Data this unit sees, or none.
template <int N>
const PackKernels<N>* same_layout(const PackKernels<N>* k) {
  return k && k->model_bytes == sizeof(Model<N>) && k->data_bytes == sizeof(Data<N, double>) ? k : nullptr;
}
}  // namespace

const char* pack_isa_name(PackIsa isa) {
  switch (isa) {
    case PackIsa::Avx2: return "avx2";
    case PackIsa::Avx512: return "avx512";
    case PackIsa::Off: break;
  }
  return "off";
}

PackIsa widest_pack_isa() {
  static const PackIsa isa = cpu_has(PackIsa::Avx512) ? PackIsa::Avx512
                             : cpu_has(PackIsa::Avx2) ? PackIsa::Avx2
                                                      : PackIsa::Off;
  return isa;
}

bool parse_pack_isa(const char* word, PackIsa& isa) {
  const std::string w = word ? word : "";
  if (w == "off") isa = PackIsa::Off;
  else if (w == "avx2") isa = PackIsa::Avx2;
  else if (w == "avx512") isa = widest_pack_isa();  // pack_kernels narrows further
  else return false;
  return true;
}

template <>
const PackKernels<3>* pack_kernels<3>(PackIsa isa) {
#if defined(LOOPSIM_PACK_AVX2)
  // three chains fill half of AVX-512's 8 lanes: AVX2's 4 serve them as well
  if (isa != PackIsa::Off && cpu_has(PackIsa::Avx2)) return same_layout(pack_kernels_avx2_3());
#endif
  (void)isa;
  return nullptr;
}

template <>
const PackKernels<6>* pack_kernels<6>(PackIsa isa) {
#if defined(LOOPSIM_PACK_AVX512)
  if (isa == PackIsa::Avx512 && cpu_has(PackIsa::Avx512)) return same_layout(pack_kernels_avx512_6());
#endif
#if defined(LOOPSIM_PACK_AVX2)
  if (isa != PackIsa::Off && cpu_has(PackIsa::Avx2)) return same_layout(pack_kernels_avx2_6());
#endif
  (void)isa;
  return nullptr;
}

const PackKernels<6>* pack_kernels_with_rows(PackIsa isa) {
#if defined(LOOPSIM_PACK_AVX512)
  if (isa == PackIsa::Avx512 && cpu_has(PackIsa::Avx512)) return same_layout(pack_kernels_avx512_6_rows());
#endif
#if defined(LOOPSIM_PACK_AVX2)
  if (isa == PackIsa::Avx2 && cpu_has(PackIsa::Avx2)) return same_layout(pack_kernels_avx2_6_rows());
#endif
  (void)isa;
  return nullptr;
}

}  // namespace loopsim

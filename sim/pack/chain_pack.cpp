#include "sim/pack/chain_pack.hpp"

#include "sim/model/data.hpp"
#include "sim/model/error.hpp"

#include <cstdlib>
#include <cstring>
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

PackIsa default_pack_isa() {
  static const PackIsa isa = [] {
    const char* env = std::getenv("LOOPSIM_SIMD");
    if (env && std::strcmp(env, "off") == 0) return PackIsa::Off;
    if (env && std::strcmp(env, "avx2") == 0) return PackIsa::Avx2;
    if (env && *env && std::strcmp(env, "avx512") != 0)
      throw InputError(std::string("environment variable LOOPSIM_SIMD: expected off, avx2 or avx512, got '") + env +
                       "'");
    // unset or avx512: the widest the CPU has (pack_kernels narrows further)
    if (cpu_has(PackIsa::Avx512)) return PackIsa::Avx512;
    if (cpu_has(PackIsa::Avx2)) return PackIsa::Avx2;
    return PackIsa::Off;
  }();
  return isa;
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

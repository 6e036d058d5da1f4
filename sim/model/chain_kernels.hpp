// What a model may carry to run its chains' stages side by side: the table
// of kernels (function pointers) and the bytes they keep in Model and Data.
// The model and the algorithms call through this table only; the chain pack
// (sim/pack/chain_pack.hpp) fills it, per instruction set.
#pragma once

#include <array>
#include <cstddef>

#include <Eigen/Core>

namespace loopsim {

template <int N> struct Model;
template <int N, class S> struct Data;

enum class PackIsa { Off, Avx2, Avx512 };

// Bytes reserved in Model and Data for a pack's lane parameters and
// per-evaluation state (the kernels check that they fit).
template <int N>
struct PackBytes {
  static constexpr std::size_t model = N == 3 ? 8192 : 32768;
  static constexpr std::size_t state = N == 3 ? 16384 : 40960;
};
template <int N> using PackModelStorage = std::array<unsigned char, PackBytes<N>::model>;
template <int N> using PackStateStorage = std::array<unsigned char, PackBytes<N>::state>;

template <int N>
struct PackKernels {
  PackIsa isa;
  // sizeof(Model<N>), sizeof(Data<N, double>) as the kernels' unit sees them:
  // pack_kernels refuses kernels built with another layout.
  std::size_t model_bytes, data_bytes;
  // The lane parameters of model's chains into model.pack_model; false when
  // the chains are not alike (then the model keeps no pack).
  bool (*prepare)(Model<N>& model);
  // Frames, [rG_phi^u] and [rG_u^phi] (eq 34) of every chain at phi (and
  // d.sin_phi / d.cos_phi of its angles); the rows of [rG_u^phi] into
  // d.G_ua / d.G_up (eq 37), every chain's platform frame (R_P, o_P) into d.frames.
  // Returns the worst chain's reciprocal condition number.
  double (*first_order)(const Model<N>& model, Data<N, double>& d, const double* phi);
  // H of every chain at d.phid (eq 3) and rV = -[rG_u^phi] H (eq 36) into d.V_a / d.V_p.
  void (*second_order)(const Model<N>& model, Data<N, double>& d);
  // [rI*] and rC of every chain (eq 4) into d.M / d.C, the bodies' centres of mass into d.body_com.
  void (*dynamics)(const Model<N>& model, Data<N, double>& d, const double* gravity);
  // For N = 6 where a row of 6 fits in one register (AVX-512; else nullptr,
  // and pack_kernels_with_rows has them for AVX2 too): ICTM's
  // mechanism-level first order, [G_a^u] = [G_u^a]^-1 with d.rcond_mech and
  // [G_a^p] = [G_u^p][G_a^u] (eqs 41, 45), the same bits as
  // ictm_first_order_mechanism; and SmallLU::invert, the same bits.
  void (*first_order_mechanism)(Data<N, double>& d);
  double (*invert)(const Eigen::Matrix<double, N, N>& A, Eigen::Matrix<double, N, N>& inv);
  // and the chains' terms of eqs 13-14 after closed_chain_platform_terms,
  // the same bits as closed_chain_dynamics.
  void (*closed_chain)(const Model<N>& model, Data<N, double>& d);
};

}  // namespace loopsim

// cpp/tests/jet_chunks.hpp — parameter Jacobians by automatic differentiation
// a chunk of parameters at a time: a model of many parameters (eucm_spline's
// 295) on a Jet of all of them would not fit on the stack (Eigen refuses
// fixed-size objects above 128 KiB), so each pass makes kJetChunk of them the
// Jet's variables and holds the others constant.
#pragma once

#include <ceres/jet.h>

#include <algorithm>

namespace conica_test {

inline constexpr int kJetChunk = 32;

/// The Jet of a chunk for a model of N parameters: all N where they fit in one chunk.
template <int N>
using ChunkJet = ceres::Jet<double, (N < kJetChunk ? N : kJetChunk)>;

/// `params` as Jets whose variables 0, 1, ... are the parameters first, first + 1, ... of the chunk.
template <typename JetModel, typename Params>
typename JetModel::Params chunk_jet_params(const Params& params, int first) {
  using J = typename JetModel::Scalar;
  typename JetModel::Params out;
  for (int i = 0; i < params.size(); ++i) {
    out[i] = (i >= first && i < first + J::DIMENSION) ? J(params[i], i - first) : J(params[i]);
  }
  return out;
}

/// The parameters of the chunk that starts at `first`, of n.
template <typename J>
int chunk_size(int first, int n) {
  return std::min<int>(J::DIMENSION, n - first);
}

}  // namespace conica_test

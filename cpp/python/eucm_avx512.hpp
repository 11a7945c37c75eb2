// cpp/python/eucm_avx512.hpp — EUCM's batch project and unproject eight
// points at a time with AVX-512, for the binding's loops (batch_loops.hpp).
// The same equations as conica/models/eucm.hpp (eq. 11, 20, 37-39) in the
// same order of operations: the same pixels, rays and validity, bit for bit.
#pragma once

#include <cstddef>

#include "conica/models/eucm.hpp"

namespace conica_python {

/// uv (x 2) and valid of the leading rows of the points X (n x 3), as
/// EUCM::project, eight at a time. Returns how many rows it did: n rounded
/// down to a multiple of eight where this CPU has AVX-512F and BMI2 and this
/// build has the kernels, else 0. The caller does the rest.
std::size_t eucm_project_avx512(const conica::EUCM<double>& camera, const double* X, std::size_t n, double* uv,
                                bool* valid);

/// rays (x 3) and valid of the leading rows of the pixels uv (n x 2), as
/// EUCM::unproject; returns how many, as eucm_project_avx512.
std::size_t eucm_unproject_avx512(const conica::EUCM<double>& camera, const double* uv, std::size_t n, double* rays,
                                  bool* valid);

}  // namespace conica_python

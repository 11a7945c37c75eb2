// cpp/python/batch_arrays.hpp — the numpy array types of conica._core's batch
// calls and their one row-count check, shared by every binding file.
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstddef>
#include <string>

namespace conica_python {

namespace nb = nanobind;

using Points3 = nb::ndarray<const double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using Pixels = nb::ndarray<const double, nb::shape<-1, 2>, nb::c_contig, nb::device::cpu>;
using Out2 = nb::ndarray<double, nb::shape<-1, 2>, nb::c_contig, nb::device::cpu>;
using Out3 = nb::ndarray<double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using OutMask = nb::ndarray<bool, nb::shape<-1>, nb::c_contig, nb::device::cpu>;

/// Raises ValueError "WHAT has GOT rows, expected EXPECTED" unless they agree.
inline void require_rows(const char* what, std::size_t got, std::size_t expected) {
  if (got != expected) {
    throw nb::value_error(
        (std::string(what) + " has " + std::to_string(got) + " rows, expected " + std::to_string(expected)).c_str());
  }
}

}  // namespace conica_python

// The parts of conica/calib/problem.hpp that are not plain data.
#include "conica/calib/problem.hpp"

#include <stdexcept>

namespace conica::calib {

Loss parse_loss(const std::string& name) {
  if (name == "none") return Loss::kNone;
  if (name == "huber") return Loss::kHuber;
  if (name == "cauchy") return Loss::kCauchy;
  throw std::invalid_argument("loss must be 'none', 'huber' or 'cauchy', got '" + name + "'");
}

}  // namespace conica::calib

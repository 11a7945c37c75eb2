// conica/conica.hpp — everything of the header-only core.
#pragma once

#include "conica/analysis/eucm_surface.hpp"
#include "conica/batch.hpp"
#include "conica/registry.hpp"

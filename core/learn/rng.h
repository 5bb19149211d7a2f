// The one random source lives in core/base/rng.h (below core/plant, which draws sensor noise).
// This forwarding header keeps includes of branches in flight building; include core/base/rng.h.
#pragma once

#include "core/base/rng.h"

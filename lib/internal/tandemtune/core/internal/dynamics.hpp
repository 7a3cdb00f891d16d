// The right-hand side of the closed loop and its parts (docs/model.md §2–§4, docs/design.md): one
// header for what the simulator, the tests and the benchmarks evaluate.
#pragma once

#include "tandemtune/core/closed_loop.hpp"
#include "tandemtune/core/part_lists.hpp"

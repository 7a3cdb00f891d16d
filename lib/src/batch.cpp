#include "tandemtune/core/batch.hpp"

#include <vector>

#include "tandemtune/core/internal/integrators.hpp"

namespace tandemtune {

// One per instruction set, each in a file of its own compiled for it (batch_<isa>.cpp).
std::unique_ptr<BatchKernel> MakeBatchKernel_avx512();
std::unique_ptr<BatchKernel> MakeBatchKernel_avx2();
std::unique_ptr<BatchKernel> MakeBatchKernel_sse2();

BatchKernel::~BatchKernel() = default;

std::unique_ptr<BatchKernel> MakeBatchKernel() {
#if defined(__x86_64__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return MakeBatchKernel_avx512();
  if (__builtin_cpu_supports("avx2")) return MakeBatchKernel_avx2();
  return MakeBatchKernel_sse2();
#else
  return nullptr;
#endif
}

std::unique_ptr<BatchKernel> MakeBaselineBatchKernel() {
#if defined(__x86_64__)
  return MakeBatchKernel_sse2();
#else
  return nullptr;
#endif
}

namespace {

const BatchKernel* CpuKernel() {
  static const std::unique_ptr<BatchKernel> kernel = MakeBatchKernel();
  return kernel.get();
}

}  // namespace

std::size_t BatchWidth() {
  return CpuKernel() != nullptr ? CpuKernel()->width() : 1;
}

const char* BatchInstructionSet() {
  return CpuKernel() != nullptr ? CpuKernel()->instruction_set() : "none";
}

BatchKernel* Workspace::GetBatchKernel() {
  if (!batch_made_) {
    batch_ = MakeBatchKernel();
    batch_made_ = true;
  }
  return batch_.get();
}

void SimulateEach(std::span<const RunRequest> runs, Workspace& workspace,
                  std::span<RunResult> results, StopToken stop, bool batch) {
  BatchKernel* kernel = batch ? workspace.GetBatchKernel() : nullptr;
  if (kernel == nullptr) {
    for (std::size_t i = 0; i < runs.size(); ++i) {
      results[i] = Simulate(*runs[i].model, *runs[i].numerics, workspace, nullptr, stop);
    }
    return;
  }
  std::vector<SimulationParams> resolved;
  resolved.reserve(runs.size());
  for (const RunRequest& r : runs) resolved.push_back(ResolveRun(*r.model, *r.numerics));
  std::vector<const Model*> lanes;
  lanes.reserve(kernel->width());
  bool rerun[64];
  std::size_t i = 0;
  while (i < runs.size()) {
    const RunRequest& first = runs[i];
    if (!Batchable(*first.model, resolved[i]) || !kernel->Supports(*first.model->composition)) {
      results[i] =
          SimulateResolved(*first.model, *first.numerics, resolved[i], workspace, nullptr, stop);
      ++i;
      continue;
    }
    // The longest run of requests of one structure and resolved numerics, up to the width.
    lanes.assign(1, first.model);
    std::size_t end = i + 1;
    while (end < runs.size() && lanes.size() < kernel->width() && resolved[end] == resolved[i] &&
           SameStructure(*runs[end].model, *first.model)) {
      lanes.push_back(runs[end].model);
      ++end;
    }
    const std::span<bool> marks(rerun, lanes.size());
    kernel->Run(lanes, resolved[i], results.subspan(i, lanes.size()), marks, stop);
    for (std::size_t j = 0; j < lanes.size(); ++j) {
      if (marks[j])
        results[i + j] = SimulateResolved(*lanes[j], *runs[i + j].numerics, resolved[i + j],
                                          workspace, nullptr, stop);
    }
    i = end;
  }
}

}  // namespace tandemtune

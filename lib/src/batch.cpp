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

// One batch from item `first` of `count`: the longest run of items of its structure and numerics,
// up to `width`, their models into `lanes`; returns the end of the run.
template <class ModelAt, class NumericsAt>
std::size_t Batch(std::size_t first, std::size_t count, std::size_t width, const ModelAt& model_at,
                  const NumericsAt& numerics_at, std::vector<const Model*>& lanes) {
  const Model& model = model_at(first);
  const SimulationParams& numerics = numerics_at(first);
  lanes.assign(1, &model);
  std::size_t end = first + 1;
  while (end < count && lanes.size() < width && numerics_at(end) == numerics &&
         SameStructure(model_at(end), model)) {
    lanes.push_back(&model_at(end));
    ++end;
  }
  return end;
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
  const auto model_at = [&](std::size_t k) -> const Model& { return *runs[k].model; };
  const auto alone = [&](std::size_t i) {
    return SimulateResolved(*runs[i].model, *runs[i].numerics, resolved[i], workspace, nullptr,
                            stop);
  };
  // The fixed-step runs that departed in a batch, each with its step-doubling check to make.
  struct Retry {
    std::size_t run;
    DepartureRetry check;
  };
  std::vector<Retry> retries;
  std::vector<const Model*> lanes;
  lanes.reserve(kernel->width());
  bool rerun[64];
  std::size_t i = 0;
  while (i < runs.size()) {
    const RunRequest& first = runs[i];
    if (!Batchable(*first.model, resolved[i]) || !kernel->Supports(*first.model->composition)) {
      results[i] = alone(i);
      ++i;
      continue;
    }
    const std::size_t end = Batch(
        i, runs.size(), kernel->width(), model_at,
        [&](std::size_t k) -> const SimulationParams& { return resolved[k]; }, lanes);
    const std::span<bool> marks(rerun, lanes.size());
    kernel->Run(lanes, resolved[i], results.subspan(i, lanes.size()), marks, stop);
    for (std::size_t j = 0; j < lanes.size(); ++j) {
      const RunResult& r = results[i + j];
      if (marks[j]) {
        results[i + j] = alone(i + j);
      } else if (IsDeparture(r.status)) {
        // The kernel gave the first attempt (fixed-step rk4 only): with `auto` the check is
        // SimulateWithRetries's, which the batches below make; a step the user chose may have
        // been halved before the first attempt, so such a run goes alone.
        if (runs[i + j].numerics->integrator == IntegratorKind::kAuto) {
          retries.push_back({i + j, DepartureRetry(r, 0)});
        } else {
          results[i + j] = alone(i + j);
        }
      }
    }
    i = end;
  }
  // The checks' attempts at ever halved steps, in batches of one structure and numerics.
  std::vector<Retry> next;
  std::vector<RunResult> attempts(kernel->width());
  const auto attempt_numerics = [&](const Retry& r) {
    SimulationParams n = resolved[r.run];
    n.rk4_step = r.check.NextStep();
    return n;
  };
  while (!retries.empty()) {
    next.clear();
    for (std::size_t a = 0; a < retries.size();) {
      const std::size_t b = Batch(
          a, retries.size(), kernel->width(),
          [&](std::size_t k) -> const Model& { return model_at(retries[k].run); },
          [&](std::size_t k) { return attempt_numerics(retries[k]); }, lanes);
      const std::span<bool> marks(rerun, lanes.size());
      kernel->Run(lanes, attempt_numerics(retries[a]), std::span(attempts).first(lanes.size()),
                  marks, stop);
      for (std::size_t j = 0; j < lanes.size(); ++j) {
        Retry& r = retries[a + j];
        if (marks[j]) {  // to be rerun: the whole run alone, its check included
          results[r.run] = alone(r.run);
        } else if (r.check.Take(attempts[j], runs[r.run].numerics->output_step)) {
          results[r.run] = r.check.result();
        } else if (r.check.More()) {
          next.push_back(std::move(r));
        } else {  // SimulateWithRetries's ending: integration failed, or auto's BDF alone
          results[r.run] =
              runs[r.run].model->disturbance.fixed_step ? r.check.Failed() : alone(r.run);
        }
      }
      a = b;
    }
    retries.swap(next);
  }
}

}  // namespace tandemtune

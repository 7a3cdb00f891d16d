// Batches of runs (docs/performance.md, "Batches of runs"): W runs integrated in lock-step, the
// right-hand side instantiated on a SIMD batch of W doubles, one run per lane. W is the CPU's
// (8 with AVX-512, 4 with AVX2, 2 with SSE2), chosen at run time. Every lane computes the very
// operations the scalar run does, in the same order (lanes.hpp), so a batched run's result is bit
// for bit Simulate's, whatever W: sweeps keep their bytes on every machine, thread and rank count.
#pragma once

#include <cstddef>
#include <memory>
#include <span>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/run_numerics.hpp"
#include "tandemtune/core/simulator.hpp"

namespace tandemtune {

/// One run to make: its model and its numerics (unresolved, as Simulate takes them).
struct RunRequest {
  const Model* model = nullptr;
  const SimulationParams* numerics = nullptr;
};

/// The lock-step integrator of one instruction set (lib/src/batch_kernel.hpp). Run integrates up
/// to width() runs of one structure (SameStructure) and one resolved numerics, and marks the lanes
/// that left the valid region or the fixed step's stability (`rerun`): Simulate reruns those
/// alone, with its step halving, so their results are its own as well.
class BatchKernel {
 public:
  virtual ~BatchKernel();  // out of line (batch.cpp): no kernel file emits the vtable
  virtual std::size_t width() const = 0;
  virtual const char* instruction_set() const = 0;
  /// Whether this kernel integrates the composition: every one of the library's, and on the
  /// baseline kernel those registered with a batch entry (compose.hpp).
  virtual bool Supports(const Composition& composition) const = 0;
  virtual void Run(std::span<const Model* const> models, const SimulationParams& resolved,
                   std::span<RunResult> results, std::span<bool> rerun, StopToken stop) = 0;
};

/// The kernel for this CPU, or nullptr where no SIMD kernel was built.
std::unique_ptr<BatchKernel> MakeBatchKernel();
/// The baseline instruction set's kernel (SSE2 on x86-64: every such CPU has it), or nullptr.
std::unique_ptr<BatchKernel> MakeBaselineBatchKernel();

/// Lanes per batch on this CPU (1: no batches), and the instruction set's name ("avx512f",
/// "avx2", "sse2", "none").
std::size_t BatchWidth();
const char* BatchInstructionSet();

/// results[i] = Simulate(*runs[i].model, *runs[i].numerics, workspace, nullptr, stop), bit for bit;
/// consecutive batchable runs of one structure and resolved numerics go through the kernel W at a
/// time,
/// unless `batch` is false (the scalar baseline).
void SimulateEach(std::span<const RunRequest> runs, Workspace& workspace,
                  std::span<RunResult> results, StopToken stop = {}, bool batch = true);

}  // namespace tandemtune

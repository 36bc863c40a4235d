#pragma once
// `lhmp train --distributed`: the MPI communicator the NeMo trainer sums its gradients through
// (docs/scaling.md). Built only with LHMP_MPI (OpenMPI from Debian); without it --distributed is
// an error that says so.

#include <memory>

#include "lhmp/nemo/Trainer.hpp"

namespace lhmp::app {

/// True if this build has MPI.
bool mpiAvailable();

/// Initialises MPI (once) and returns the world communicator: rank, size, in-place sums. MPI is
/// finalised at exit. Throws InvalidArgument in a build without MPI.
const nemo::Communicator& mpiWorld();

/// Ends every rank after an error on one of them (the others would wait in a sum forever).
[[noreturn]] void mpiAbort(int code);

}  // namespace lhmp::app

#include "Distributed.hpp"

#include <cstdlib>

#include "lhmp/mod/Error.hpp"

#if LHMP_HAVE_MPI
#include <mpi.h>
#endif

namespace lhmp::app {

#if LHMP_HAVE_MPI
namespace {

// MPI's sums take an int count: large buffers go in pieces.
template <class T>
void sumInPlace(T* data, std::size_t n, MPI_Datatype type) {
  constexpr std::size_t kPiece = 1u << 30;
  for (std::size_t off = 0; off < n; off += kPiece) {
    const int k = static_cast<int>(std::min(kPiece, n - off));
    MPI_Allreduce(MPI_IN_PLACE, data + off, k, type, MPI_SUM, MPI_COMM_WORLD);
  }
}

}  // namespace

bool mpiAvailable() { return true; }

const nemo::Communicator& mpiWorld() {
  static const nemo::Communicator comm = [] {
    int inited = 0;
    MPI_Initialized(&inited);
    if (!inited) {
      MPI_Init(nullptr, nullptr);
      std::atexit([] {
        int fin = 0;
        MPI_Finalized(&fin);
        if (!fin) MPI_Finalize();
      });
    }
    nemo::Communicator c;
    MPI_Comm_rank(MPI_COMM_WORLD, &c.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &c.size);
    c.sum_floats = [](float* d, std::size_t n) { sumInPlace(d, n, MPI_FLOAT); };
    c.sum_doubles = [](double* d, std::size_t n) { sumInPlace(d, n, MPI_DOUBLE); };
    return c;
  }();
  return comm;
}

void mpiAbort(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

#else

bool mpiAvailable() { return false; }

const nemo::Communicator& mpiWorld() {
  throw InvalidArgument(
      "--distributed: this lhmp was built without MPI (install libopenmpi-dev and configure with "
      "-DLHMP_MPI=ON)");
}

void mpiAbort(int code) { std::exit(code); }

#endif

}  // namespace lhmp::app

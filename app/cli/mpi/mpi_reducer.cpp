#include "mpi/mpi_reducer.hpp"

#include <mpi.h>

#include <cstdlib>
#include <limits>

#include "core/util/error.hpp"

namespace md::cli {
namespace {

class MpiReducer : public svbrdf::Reducer {
public:
  MpiReducer() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void sum(double* v, size_t n) const override {
    // in pieces of at most INT_MAX values (MPI counts are int)
    constexpr size_t kPiece = size_t(std::numeric_limits<int>::max());
    for (size_t at = 0; at < n; at += kPiece) {
      const int count = int(std::min(kPiece, n - at));
      if (MPI_Allreduce(MPI_IN_PLACE, v + at, count, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD) != MPI_SUCCESS)
        throw IoError("MPI", "MPI_Allreduce", "the all-reduce failed");
    }
  }

private:
  int rank_ = 0, size_ = 1;
};

bool launchedByMpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

MpiContext::MpiContext() {
  if (launchedByMpirun()) {
    int provided = 0;
    // The fit's threads never call MPI: only the calling thread does.
    if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
      throw IoError("MPI", "MPI_Init_thread", "MPI did not start");
    active_ = true;
    reducer_ = std::make_unique<MpiReducer>();
  } else {
    reducer_ = std::make_unique<svbrdf::LocalReducer>();
  }
}

MpiContext::~MpiContext() {
  if (active_) MPI_Finalize();
}

void MpiContext::abort(int code) const {
  if (active_) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

}  // namespace md::cli

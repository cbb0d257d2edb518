#pragma once
// The distributed fit's reducer over Open MPI (built with MICRODOME_MPI): the one place that
// includes mpi.h. core/ knows only svbrdf::Reducer (tests/architecture keeps MPI out of it).
#include <memory>

#include "core/svbrdf/fit.hpp"

namespace md::cli {

// MPI for the life of the object, when the process was started by mpirun (Open MPI's launcher
// sets OMPI_COMM_WORLD_SIZE; PMI_SIZE / PMIX_RANK for other launchers): MPI_Init, a Reducer over
// MPI_COMM_WORLD (MPI_Allreduce, MPI_SUM), MPI_Finalize. Otherwise no MPI at all and a
// LocalReducer (a plain run pays nothing for MPI).
class MpiContext {
public:
  MpiContext();
  ~MpiContext();
  MpiContext(const MpiContext&) = delete;
  MpiContext& operator=(const MpiContext&) = delete;
  const svbrdf::Reducer& reducer() const { return *reducer_; }
  bool active() const { return active_; }
  // Ends every process of the run (MPI_Abort) after an error on this one: the others would wait
  // in the next collective call for ever.
  [[noreturn]] void abort(int code) const;

private:
  bool active_ = false;
  std::unique_ptr<svbrdf::Reducer> reducer_;
};

}  // namespace md::cli

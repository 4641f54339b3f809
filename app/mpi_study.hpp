#pragma once
// The study runner over MPI ranks (built with CPMSIM_WITH_MPI; a stub otherwise). Rank 0 hands
// out chunks of the job list, as many jobs as the lane width (study_lane_width), one at a time
// to the other ranks, which ask for the next one before they start the current one, and runs
// chunks itself between answering. Each rank runs a chunk on one thread as one group of lanes
// (run_study), so a rank gains what a thread does from the lanes; the outcomes, the same bits
// whatever the width, travel back to rank 0, which alone writes the outputs. A job that fails
// is an outcome (its status), never the end of the study. After options.cancel is set, no chunk
// starts on any rank and the jobs not run are left not run (outcome.ran false).

#include <cstddef>
#include <functional>
#include <vector>

#include "cpmsim/study/study.hpp"

namespace cpmsim::cli {

/// Starts MPI when the process was started by mpirun/srun (its environment says so) and
/// `wanted`; a no-op otherwise. Call once, at the start of main.
void mpi_start(int& argc, char**& argv, bool wanted);
/// Ends MPI if started.
void mpi_stop();
/// After an error on this rank (printed): with other ranks, ends the whole job with `code`
/// (MPI_Abort; mpirun then stops every rank), since they may be waiting for this one and would
/// wait forever; a no-op without MPI or with one rank.
void mpi_abort_on_error(int code);
/// The number of ranks (1 without MPI) and this one's (0 without MPI).
int mpi_size();
int mpi_rank();

/// Runs the jobs over the ranks; on rank 0 outcomes[job] holds every job's outcome afterwards.
/// Every rank must call it with the same plan; the jobs are rank 0's (sent to the others, so a
/// resumed study's list is read on rank 0 alone). Returns how many jobs ran. `done`: on
/// rank 0, called with each job as its outcome arrives (the journal).
std::size_t run_study_mpi(const StudyPlan& plan, const std::vector<std::size_t>& jobs,
                          std::vector<StudyOutcome>& outcomes, const BatchOptions& options,
                          const std::function<void(std::size_t)>& done = {});

}  // namespace cpmsim::cli

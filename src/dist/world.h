// The processes this gridrl runs in. Launched by an MPI launcher (mpirun, mpiexec, Slurm's
// srun) and built with MPI (-DGRIDRL_MPI=ON, which scripts/setup does when OpenMPI is
// installed), world() is MPI's world communicator; otherwise a single process. MPI is started
// on the first call, only when a launcher's environment says there is one, so a plain
// `gridrl ...` never touches MPI.
#pragma once

#include "common/communicator.h"

namespace gridrl::dist {

// Throws Error when launched as one of several processes by a gridrl built without MPI (each
// would train alone and all would write the same files).
const Communicator& world();
bool built_with_mpi();
// After a fatal error in this process: when it is one of several, stops them all (the others
// would wait forever for it in a collective) with `exit_code`; otherwise returns.
void abort_run_if_distributed(int exit_code);

}  // namespace gridrl::dist

#pragma once
// MPI for the verifier's campaigns, and only there: MPI is initialised when
// the process was started by mpirun (OpenMPI sets OMPI_COMM_WORLD_SIZE; PMI
// and PMIx launchers their own variables); otherwise this is a world of one
// and MPI is never touched, so `jezero` runs without mpirun.
#include <string>
#include <vector>

namespace jezero::verify {

class MpiWorld {
 public:
  MpiWorld();
  ~MpiWorld();
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;

  bool active() const { return active_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }

  void barrier() const;
  // Rank 0 gets every rank's string in rank order; the others get nothing.
  std::vector<std::string> gather(const std::string& mine) const;
  // Every rank gets rank 0's value.
  int broadcast(int value) const;
  // True on every rank when `ok` is true on every rank.
  bool all(bool ok) const;

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

// True when the environment says an MPI launcher started this process.
bool launched_by_mpirun();

}  // namespace jezero::verify

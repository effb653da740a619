#pragma once
/// The MPI world of a sweep: the ranks mpirun started, or a world of one when the program was
/// not started by mpirun (MPI is then never initialised).
namespace mineloop::app {

class MpiWorld {
 public:
  MpiWorld();
  ~MpiWorld();
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  /// The largest of every rank's `code` (a collective call: every rank must make it).
  int maxOver(int code) const;

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

}  // namespace mineloop::app

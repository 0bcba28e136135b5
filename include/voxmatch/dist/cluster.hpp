#pragma once
// The processes of one run: a single process when voxmatch is started plainly, the ranks of an
// MPI job when it is started by an MPI launcher (mpirun, mpiexec, srun with an MPI plugin).
//
// Every collective step goes through Cluster::agree: each rank runs its share, and every rank
// then learns whether any rank failed. A failure anywhere becomes the same exception on every
// rank (the error of the failing item that comes first), so that ranks never wait on one
// another after an error and the error reported is the one a single process would report.

#include <cstdint>
#include <exception>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace voxmatch::dist {

/// An error raised on some rank, as every rank rethrows it from Cluster::agree: a DataError or
/// OptionError keeps its one-line what(); `internal` marks anything else (a bug).
class ForwardedError : public std::runtime_error {
 public:
  ForwardedError(const std::string& what, bool internal)
      : std::runtime_error(what), internal_(internal) {}
  [[nodiscard]] bool internal() const { return internal_; }

 private:
  bool internal_;
};

/// Bytes written field by field for a message between ranks, and read back in the same order.
class Packer {
 public:
  void u64(std::uint64_t v);
  void f64(double v);
  void str(std::string_view s);
  [[nodiscard]] const std::string& bytes() const { return bytes_; }
  [[nodiscard]] std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

/// Reads what a Packer wrote; throws std::runtime_error when the bytes run out.
class Unpacker {
 public:
  explicit Unpacker(std::string_view bytes) : bytes_(bytes) {}
  std::uint64_t u64();
  double f64();
  std::string str();
  [[nodiscard]] bool done() const { return at_ == bytes_.size(); }

 private:
  std::string_view bytes_;
  std::size_t at_ = 0;
};

/// The key of a rank that did not fail in Cluster::agree.
inline constexpr std::uint64_t kNoFailure = std::numeric_limits<std::uint64_t>::max();

/// An exception as bytes (its kind and its fields), and back. A DataError comes back as the same
/// DataError (file, line, message, value); anything else as a ForwardedError with the same
/// what() (a std::filesystem::filesystem_error as a DataError naming its path, as the CLI
/// reports it).
[[nodiscard]] std::string packError(const std::exception_ptr& error);
[[noreturn]] void rethrowPacked(std::string_view bytes);

class Cluster {
 public:
  /// The cluster of this process. The first call decides: under an MPI launcher (the
  /// environment of Open MPI's mpirun, PMIx or PMI) MPI is initialised and the cluster is its
  /// world; otherwise it is this process alone and MPI is never touched. Throws
  /// std::runtime_error when the launcher asks for several processes that this build or the
  /// launcher cannot join (voxmatch built without MPI; srun without an MPI plugin).
  static Cluster& world();

  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }
  [[nodiscard]] bool root() const { return rank_ == 0; }
  [[nodiscard]] bool distributed() const { return size_ > 1; }

  /// Collective (every rank calls it, with the same `step`, in the same order): runs `work`
  /// here; then, when work threw on any rank, every rank throws the error of the rank with the
  /// smallest `failure_key` (ties: the lowest rank): keys order errors as a single process
  /// would meet them (the item's index in the dataset, the line in a file). `work` may set
  /// `failure_key` before throwing; it stays 0 otherwise. Ranks that call agree with different
  /// steps are a bug; the job is then aborted. In one process, work's exception passes through.
  void agree(std::string_view step, const std::function<void(std::uint64_t& failure_key)>& work);
  /// agree() for work whose errors all rank alike (key 0).
  void agree(std::string_view step, const std::function<void()>& work);

  /// Collective: the root's `bytes` on every rank.
  [[nodiscard]] std::string broadcast(std::string bytes) const;
  /// Collective: the root's value on every rank.
  [[nodiscard]] std::uint64_t broadcast(std::uint64_t value) const;
  /// Collective: every rank's `bytes`, in rank order, on the root (empty elsewhere).
  [[nodiscard]] std::vector<std::string> gather(const std::string& bytes) const;
  /// Point to point: messages between two ranks arrive in the order they were sent.
  void send(int to, const std::string& bytes) const;
  [[nodiscard]] std::string receive(int from) const;

  /// Ends the run: in a distributed run every rank learns the root's exit code and MPI is
  /// finalised; returns the code every rank should exit with. Collective.
  [[nodiscard]] int finish(int root_exit_code);
  /// Stops every rank at once (MPI_Abort) with `exit_code`: for an error that only this rank
  /// met outside agree(), when the others may be waiting on it.
  [[noreturn]] void abort(int exit_code) const;

 private:
  Cluster() = default;
  int rank_ = 0;
  int size_ = 1;
  bool mpi_ = false;
};

}  // namespace voxmatch::dist

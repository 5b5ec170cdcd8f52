// ranks.hpp over MPI (APX_HAVE_MPI), or one process. The only includer of mpi.h.
#include "apx/runtime/ranks.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#ifdef APX_HAVE_MPI
#include <mpi.h>
#endif

namespace apx::ranks {

namespace {
int rank_ = 0, size_ = 1;
std::atomic<std::uint64_t> sent_[kChannels] = {};
#ifdef APX_HAVE_MPI
bool started_ = false;
MPI_Comm channels_[kChannels];
// MPI's counts are ints: larger messages go in pieces
constexpr std::uint64_t kPiece = std::uint64_t{1} << 30;

// Open MPI's mpirun, PMIx (srun, prterun) or PMI (MPICH, srun --mpi=pmi2) started this process.
bool launched() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}
MPI_Comm comm(int channel) {
  if (channel < 0 || channel >= kChannels) throw std::logic_error("ranks: no such channel");
  return channels_[channel];
}
void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    std::fprintf(stderr, "apx: rank %d: %s failed (MPI error %d)\n", rank_, what, rc);
    MPI_Abort(MPI_COMM_WORLD, 4);
  }
}
// Sends and receives the pieces of one exchange: out[r] to rank r, in[r] (sized) from rank r.
void exchange_pieces(MPI_Comm c, const std::vector<const Bytes*>& out, std::vector<Bytes>& in) {
  std::vector<MPI_Request> requests;
  for (int r = 0; r < size_; ++r) {
    if (r == rank_) continue;
    for (std::uint64_t at = 0, tag = 0; at < in[r].size(); at += kPiece, ++tag) {
      requests.emplace_back();
      const int n = static_cast<int>(std::min(kPiece, in[r].size() - at));
      check(MPI_Irecv(in[r].data() + at, n, MPI_BYTE, r, static_cast<int>(tag), c, &requests.back()), "MPI_Irecv");
    }
  }
  for (int r = 0; r < size_; ++r) {
    if (r == rank_ || !out[r]) continue;
    for (std::uint64_t at = 0, tag = 0; at < out[r]->size(); at += kPiece, ++tag) {
      requests.emplace_back();
      const int n = static_cast<int>(std::min(kPiece, out[r]->size() - at));
      check(MPI_Isend(out[r]->data() + at, n, MPI_BYTE, r, static_cast<int>(tag), c, &requests.back()), "MPI_Isend");
    }
  }
  check(MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
}
#endif
}  // namespace

void start(int* argc, char*** argv) {
#ifdef APX_HAVE_MPI
  if (!launched()) return;
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_MULTIPLE, &provided) != MPI_SUCCESS) {
    std::fprintf(stderr, "apx: error: MPI_Init_thread failed\n");
    std::exit(4);
  }
  started_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (provided < MPI_THREAD_MULTIPLE && size_ > 1) {
    if (rank_ == 0)
      std::fprintf(stderr,
                   "apx: error: this MPI library does not provide MPI_THREAD_MULTIPLE, which bounds mode's two passes need "
                   "side by side (fix: an Open MPI built with thread support, as Debian's is)\n");
    MPI_Abort(MPI_COMM_WORLD, 4);
  }
  for (MPI_Comm& c : channels_) MPI_Comm_dup(MPI_COMM_WORLD, &c);
#else
  (void)argc, (void)argv;
#endif
}

void stop() {
#ifdef APX_HAVE_MPI
  if (!started_) return;
  for (MPI_Comm& c : channels_) MPI_Comm_free(&c);
  MPI_Finalize();
  started_ = false;
#endif
}

void abort(int code) {
#ifdef APX_HAVE_MPI
  if (started_) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

bool built_with_mpi() {
#ifdef APX_HAVE_MPI
  return true;
#else
  return false;
#endif
}

int rank() { return rank_; }
int size() { return size_; }
std::uint64_t bytes_sent(int channel) { return channel >= 0 && channel < kChannels ? sent_[channel].load() : 0; }

std::vector<Bytes> all_to_all(int channel, std::vector<Bytes>& send) {
  if (static_cast<int>(send.size()) != size_) throw std::logic_error("ranks::all_to_all: one buffer per rank");
  std::vector<Bytes> recv(size_);
  recv[rank_].swap(send[rank_]);
#ifdef APX_HAVE_MPI
  if (size_ > 1) {
    const MPI_Comm c = comm(channel);
    std::vector<std::uint64_t> out_n(size_), in_n(size_);
    for (int r = 0; r < size_; ++r) out_n[r] = send[r].size();
    check(MPI_Alltoall(out_n.data(), 1, MPI_UINT64_T, in_n.data(), 1, MPI_UINT64_T, c), "MPI_Alltoall");
    std::vector<const Bytes*> out(size_, nullptr);
    for (int r = 0; r < size_; ++r) {
      if (r != rank_) {
        recv[r].resize(in_n[r]);
        out[r] = &send[r];
        sent_[channel] += out_n[r];
      }
    }
    exchange_pieces(c, out, recv);
  }
#else
  (void)channel;
#endif
  for (Bytes& b : send) Bytes().swap(b);
  return recv;
}

std::uint64_t sum(int channel, std::uint64_t v) {
#ifdef APX_HAVE_MPI
  if (size_ > 1) check(MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_UINT64_T, MPI_SUM, comm(channel)), "MPI_Allreduce");
#else
  (void)channel;
#endif
  return v;
}

std::uint64_t max(int channel, std::uint64_t v) {
#ifdef APX_HAVE_MPI
  if (size_ > 1) check(MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_UINT64_T, MPI_MAX, comm(channel)), "MPI_Allreduce");
#else
  (void)channel;
#endif
  return v;
}

double max(int channel, double v) {
#ifdef APX_HAVE_MPI
  if (size_ > 1) check(MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, comm(channel)), "MPI_Allreduce");
#else
  (void)channel;
#endif
  return v;
}

bool any(int channel, bool v) { return max(channel, static_cast<std::uint64_t>(v)) != 0; }

std::vector<std::uint64_t> all_gather(int channel, std::uint64_t v) {
  std::vector<std::uint64_t> all(size_, v);
#ifdef APX_HAVE_MPI
  if (size_ > 1) check(MPI_Allgather(&v, 1, MPI_UINT64_T, all.data(), 1, MPI_UINT64_T, comm(channel)), "MPI_Allgather");
#else
  (void)channel;
#endif
  return all;
}

void broadcast(int channel, Bytes& b) {
#ifdef APX_HAVE_MPI
  if (size_ == 1) return;
  const MPI_Comm c = comm(channel);
  std::uint64_t n = b.size();
  check(MPI_Bcast(&n, 1, MPI_UINT64_T, 0, c), "MPI_Bcast");
  b.resize(n);
  for (std::uint64_t at = 0; at < n; at += kPiece)
    check(MPI_Bcast(b.data() + at, static_cast<int>(std::min(kPiece, n - at)), MPI_BYTE, 0, c), "MPI_Bcast");
#else
  (void)channel, (void)b;
#endif
}

std::vector<Bytes> gather(int channel, const Bytes& b) {
  std::vector<Bytes> all(size_);
  if (rank_ == 0) all[0] = b;
#ifdef APX_HAVE_MPI
  if (size_ > 1) {
    const MPI_Comm c = comm(channel);
    std::uint64_t n = b.size();
    std::vector<std::uint64_t> sizes(size_);
    check(MPI_Gather(&n, 1, MPI_UINT64_T, sizes.data(), 1, MPI_UINT64_T, 0, c), "MPI_Gather");
    std::vector<const Bytes*> out(size_, nullptr);
    if (rank_ == 0) {
      for (int r = 1; r < size_; ++r) all[r].resize(sizes[r]);
    } else {
      out[0] = &b;
    }
    exchange_pieces(c, out, all);
  }
#else
  (void)channel;
#endif
  return all;
}

}  // namespace apx::ranks

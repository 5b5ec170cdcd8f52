// The processes of one run. Launched by mpirun or srun (and apx built with MPI: APX_HAVE_MPI),
// they are MPI_COMM_WORLD's ranks, and bounds mode's inductions (src/engine/bounds/)
// partition each level of beliefs over them by the hash of the merge key; everything else runs
// on every rank alike, and rank 0 alone prints and writes. Otherwise there is one rank and every
// call here is a copy or a no-op.
//
// Each pass of an induction talks on its own channel (a duplicate of MPI_COMM_WORLD): the lower
// and upper passes run side by side on two threads, and collectives of two threads must never
// meet on one communicator. Every call is collective over its channel: all ranks make it, in
// the same order. Only mpi.h's includer is src/runtime/ranks.cpp.
#pragma once
#include <cstdint>
#include <vector>

namespace apx::ranks {

// MPI_Init_thread (MPI_THREAD_MULTIPLE) when this process was launched by an MPI launcher and
// apx has MPI; else nothing. stop() finalizes; abort(code) ends every rank with that code.
void start(int* argc, char*** argv);
void stop();
[[noreturn]] void abort(int code);
bool built_with_mpi();

int rank();  // 0 .. size() - 1
int size();

constexpr int kChannels = 3;  // one per pass direction (Dir: Down, Up, Nearest)

using Bytes = std::vector<unsigned char>;
// send[r] goes to rank r; returns what each rank sent this one, recv[r] from rank r. send is
// emptied. Batches of any size (split below MPI's int counts).
std::vector<Bytes> all_to_all(int channel, std::vector<Bytes>& send);
std::uint64_t sum(int channel, std::uint64_t v);
std::uint64_t max(int channel, std::uint64_t v);
double max(int channel, double v);
bool any(int channel, bool v);
// v of every rank, in rank order
std::vector<std::uint64_t> all_gather(int channel, std::uint64_t v);
// rank 0's bytes, on every rank
void broadcast(int channel, Bytes& b);
// every rank's bytes on rank 0, in rank order (empty elsewhere)
std::vector<Bytes> gather(int channel, const Bytes& b);

// The bytes this process has sent to other ranks through all_to_all on the channel.
std::uint64_t bytes_sent(int channel);

}  // namespace apx::ranks

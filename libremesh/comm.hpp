#pragma once
// MPI wrapped as values: the communicator is always passed explicitly, never global.
#include <mpi.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "error.hpp"

namespace remesh {

// MPI_Init/MPI_Finalize as a scope.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

// What arrives from an all-to-all exchange: one contiguous buffer, sliced per source rank.
template <class T>
struct Received {
  std::vector<T> data;
  std::vector<std::size_t> offset;  // size ranks + 1
  std::span<const T> from(int rank) const {
    return {data.data() + offset[rank], offset[rank + 1] - offset[rank]};
  }
};

class Comm {
 public:
  explicit Comm(MPI_Comm comm = MPI_COMM_WORLD);
  int rank() const { return rank_; }
  int size() const { return size_; }
  MPI_Comm raw() const { return comm_; }

  void barrier() const;
  template <class T>
  T sum(T value) const { return reduce(value, MPI_SUM); }
  template <class T>
  T max(T value) const { return reduce(value, MPI_MAX); }
  template <class T>
  T min(T value) const { return reduce(value, MPI_MIN); }
  // Element-wise sum over the ranks; every rank passes the same length.
  std::vector<std::int64_t> sum(std::vector<std::int64_t> values) const {
    MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_INT64_T, MPI_SUM, comm_);
    return values;
  }
  // Sum of `value` over the ranks below this one.
  std::int64_t exclusive_scan(std::int64_t value) const;
  std::vector<std::int64_t> allgather(std::int64_t value) const;
  std::string broadcast(const std::string& text, int root) const;

  // Collective: if any rank passes a non-empty message, every rank throws CollectiveError with
  // the message of the lowest such rank. This is how one rank's bad input ends all ranks.
  void raise_if_any(const std::string& local_error) const;

  // Runs `local`, work without communication, on every rank and returns what it returns; an
  // exception it throws on any rank becomes every rank's CollectiveError (the lowest failing
  // rank's message, after `context`), so no rank is left waiting in the next collective.
  template <class Local>
  auto agree(Local&& local, const std::string& context = "") const {
    using Result = std::invoke_result_t<Local&>;
    std::string error;
    if constexpr (std::is_void_v<Result>) {
      try {
        local();
      } catch (const std::exception& e) {
        error = context + e.what();
      }
      wait_for_all();
      raise_if_any(error);
    } else {
      std::optional<Result> result;
      try {
        result.emplace(local());
      } catch (const std::exception& e) {
        error = context + e.what();
      }
      wait_for_all();
      raise_if_any(error);
      return std::move(*result);
    }
  }

  // A barrier that does not hold the core while it waits (MPICH's collectives spin): a rank
  // done early leaves its core to the threads of the ranks still working.
  void wait_for_all() const;

  // Sends send[r] to rank r, returns what every rank sent here.
  template <class T>
  Received<T> exchange(const std::vector<std::vector<T>>& send) const {
    static_assert(std::is_trivially_copyable_v<T>);
    std::vector<std::size_t> counts(size_);
    std::vector<const std::byte*> from(size_);
    for (int r = 0; r < size_; ++r) {
      counts[r] = send[r].size() * sizeof(T);
      from[r] = reinterpret_cast<const std::byte*>(send[r].data());
    }
    const std::vector<std::size_t> incoming = exchange_counts(counts);
    Received<T> out;
    out.offset.assign(size_ + 1, 0);
    for (int r = 0; r < size_; ++r) out.offset[r + 1] = out.offset[r] + incoming[r] / sizeof(T);
    out.data.resize(out.offset.back());
    std::vector<std::byte*> into(size_);
    for (int r = 0; r < size_; ++r) into[r] = reinterpret_cast<std::byte*>(out.data.data() + out.offset[r]);
    exchange_bytes(from, counts, into, incoming);
    return out;
  }

 private:
  template <class T>
  T reduce(T value, MPI_Op op) const {
    static_assert(std::is_arithmetic_v<T>);
    T out{};
    MPI_Allreduce(&value, &out, 1, mpi_type<T>(), op, comm_);
    return out;
  }
  template <class T>
  static MPI_Datatype mpi_type() {
    if constexpr (std::is_floating_point_v<T>) {
      static_assert(sizeof(T) == sizeof(double));
      return MPI_DOUBLE;
    } else if constexpr (std::is_signed_v<T>) {
      return sizeof(T) == 8 ? MPI_INT64_T : sizeof(T) == 4 ? MPI_INT32_T : MPI_INT8_T;
    } else {
      return sizeof(T) == 8 ? MPI_UINT64_T : sizeof(T) == 4 ? MPI_UINT32_T : MPI_UINT8_T;
    }
  }
  std::vector<std::size_t> exchange_counts(const std::vector<std::size_t>& send_counts) const;
  // Byte all-to-all straight between the callers' buffers; large messages go in chunks so no
  // MPI count overflows 32 bits.
  void exchange_bytes(const std::vector<const std::byte*>& send, const std::vector<std::size_t>& send_counts,
                      const std::vector<std::byte*>& recv, const std::vector<std::size_t>& recv_counts) const;
  MPI_Comm comm_;
  int rank_ = 0;
  int size_ = 1;
};

// A duplicate of a communicator, freed with the scope, for point-to-point traffic that must not
// meet anyone else's messages (Comm::exchange uses tags of its own on the original). Collective.
class PrivateComm {
 public:
  explicit PrivateComm(const Comm& comm);
  ~PrivateComm();
  PrivateComm(const PrivateComm&) = delete;
  PrivateComm& operator=(const PrivateComm&) = delete;
  const Comm& comm() const { return comm_; }

 private:
  static MPI_Comm duplicate(const Comm& comm);
  MPI_Comm raw_;
  Comm comm_;
};

}  // namespace remesh

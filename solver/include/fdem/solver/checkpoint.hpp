// Checkpoint and restart (docs/output.md, "Checkpoint and restart"): the whole state a later step
// reads, written as one versioned binary file, atomically, and read back into a Simulation built
// from the same scene and mesh, so that a restarted run goes on bit for bit as the uninterrupted
// one would. Saving and loading are the same code: each stateful struct or class lists its fields
// once in `template <class Archive> void serializeState(Archive&)`, which StateWriter and
// StateReader both walk.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <unordered_set>
#include <utility>
#include <vector>

#include "fdem/solver/output.hpp"

namespace fdem::solver {

class Simulation;

// Bumped whenever a serializeState changes what it lists: a checkpoint of another format is
// refused rather than misread. 2: ActivatedJoint::sliding_offset_2 (3D facet joints).
inline constexpr std::uint32_t kCheckpointFormat = 2;
// Its name in a results folder (written as .tmp-checkpoint.fdem, then renamed).
inline constexpr const char* kCheckpointFileName = "checkpoint.fdem";

namespace checkpoint_detail {
template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {};
template <class T>
struct IsPair : std::false_type {};
template <class A, class B>
struct IsPair<std::pair<A, B>> : std::true_type {};
template <class T>
struct IsArray : std::false_type {};
template <class T, std::size_t N>
struct IsArray<std::array<T, N>> : std::true_type {};
template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
struct IsUnorderedSet : std::false_type {};
template <class K, class H, class E, class A>
struct IsUnorderedSet<std::unordered_set<K, H, E, A>> : std::true_type {};

template <class T, class Archive>
concept HasSerializeState = requires(T& t, Archive& a) {
  t.serializeState(a);
};

// Stored as its bytes: arithmetic values and plain structs of them (no pointers, no containers).
template <class T, class Archive>
constexpr bool kRaw =
    std::is_trivially_copyable_v<T> && !std::is_pointer_v<T> && !HasSerializeState<T, Archive> &&
    !IsPair<T>::value && !IsArray<T>::value && !IsOptional<T>::value;
}  // namespace checkpoint_detail

// Appends values to a byte string.
class StateWriter {
 public:
  static constexpr bool kLoading = false;

  template <class... T>
  void io(T&... values) {
    (put(values), ...);
  }
  // A value the reader compares with its own instead of loading (what the scene and mesh fix).
  template <class T>
  void check(const T& value, std::string_view) {
    T copy = value;
    put(copy);
  }
  // A named, sized block: body(*this) writes its payload.
  template <class Body>
  void section(std::string_view name, Body&& body) {
    std::string tag(name);
    put(tag);
    const std::size_t at = out_.size();
    std::uint64_t length = 0;
    put(length);
    body(*this);
    length = out_.size() - at - sizeof(length);
    std::memcpy(out_.data() + at, &length, sizeof(length));
  }
  std::string& bytes() { return out_; }

 private:
  void raw(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  template <class T>
  void put(T& v) {
    using namespace checkpoint_detail;
    if constexpr (HasSerializeState<T, StateWriter>) {
      v.serializeState(*this);
    } else if constexpr (std::is_same_v<T, std::string>) {
      std::uint64_t n = v.size();
      put(n);
      raw(v.data(), v.size());
    } else if constexpr (IsVector<T>::value) {
      std::uint64_t n = v.size();
      put(n);
      if constexpr (kRaw<typename T::value_type, StateWriter>)
        raw(v.data(), v.size() * sizeof(typename T::value_type));
      else
        for (auto& e : v) put(e);
    } else if constexpr (IsPair<T>::value) {
      put(v.first);
      put(v.second);
    } else if constexpr (IsArray<T>::value) {
      for (auto& e : v) put(e);
    } else if constexpr (IsOptional<T>::value) {
      std::uint8_t has = v.has_value() ? 1 : 0;
      put(has);
      if (has) put(*v);
    } else if constexpr (IsUnorderedSet<T>::value) {
      // Only membership is read: stored sorted, so that the file does not depend on the buckets.
      std::vector<typename T::key_type> sorted(v.begin(), v.end());
      std::sort(sorted.begin(), sorted.end());
      put(sorted);
    } else {
      static_assert(kRaw<T, StateWriter>, "a field the checkpoint archive cannot store");
      raw(&v, sizeof(T));
    }
  }

  std::string out_;
};

// Reads what StateWriter wrote, bounds-checked: a short or inconsistent file is an InputError
// naming `where` (the checkpoint file), never a read past the end or a huge allocation.
class StateReader {
 public:
  static constexpr bool kLoading = true;

  StateReader(std::string_view bytes, std::string where)
      : bytes_(bytes), where_(std::move(where)) {}

  template <class... T>
  void io(T&... values) {
    (get(values), ...);
  }
  template <class T>
  void check(const T& value, std::string_view what) {
    T stored{};
    get(stored);
    if (!(stored == value)) mismatch(what, describe(stored), describe(value));
  }
  template <class Body>
  void section(std::string_view name, Body&& body) {
    std::string tag;
    get(tag);
    if (tag != name) corrupt(std::string("section '") + std::string(name) + "' missing");
    std::uint64_t length = 0;
    get(length);
    if (length > remaining()) corrupt("section '" + tag + "' truncated");
    StateReader inner(bytes_.substr(at_, static_cast<std::size_t>(length)), where_);
    body(inner);
    if (inner.remaining() != 0) corrupt("section '" + tag + "' longer than this fdem reads");
    at_ += static_cast<std::size_t>(length);
  }
  std::size_t remaining() const { return bytes_.size() - at_; }
  void skipRest() { at_ = bytes_.size(); }
  [[noreturn]] void corrupt(const std::string& what) const;

 private:
  [[noreturn]] void mismatch(std::string_view what, const std::string& stored,
                             const std::string& here) const;
  template <class T>
  static std::string describe(const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
      return v ? "true" : "false";
    } else if constexpr (std::is_floating_point_v<T>) {
      return describeDouble(static_cast<double>(v));
    } else if constexpr (std::is_integral_v<T>) {
      return std::to_string(v);
    } else if constexpr (std::is_enum_v<T>) {
      return std::to_string(static_cast<long long>(v));
    } else {
      return std::string(v);
    }
  }
  static std::string describeDouble(double v);
  void raw(void* p, std::size_t n) {
    if (n > remaining()) corrupt("truncated");
    if (n > 0) std::memcpy(p, bytes_.data() + at_, n);
    at_ += n;
  }
  std::uint64_t count(std::size_t element_bytes) {
    std::uint64_t n = 0;
    raw(&n, sizeof(n));
    // Each element takes at least one byte (element_bytes for stored-as-bytes ones): a count the
    // rest of the file cannot hold is corruption, refused before anything is allocated for it.
    if (n > remaining() / std::max<std::size_t>(element_bytes, 1)) corrupt("a length past its end");
    return n;
  }
  template <class T>
  void get(T& v) {
    using namespace checkpoint_detail;
    if constexpr (HasSerializeState<T, StateReader>) {
      v.serializeState(*this);
    } else if constexpr (std::is_same_v<T, std::string>) {
      v.resize(static_cast<std::size_t>(count(1)));
      raw(v.data(), v.size());
    } else if constexpr (IsVector<T>::value) {
      using E = typename T::value_type;
      if constexpr (kRaw<E, StateReader>) {
        // resize keeps the buffer when it has the room: views of it (the splitter's) stay valid.
        v.resize(static_cast<std::size_t>(count(sizeof(E))));
        raw(v.data(), v.size() * sizeof(E));
      } else {
        v.resize(static_cast<std::size_t>(count(1)));
        for (auto& e : v) get(e);
      }
    } else if constexpr (IsPair<T>::value) {
      get(v.first);
      get(v.second);
    } else if constexpr (IsArray<T>::value) {
      for (auto& e : v) get(e);
    } else if constexpr (IsOptional<T>::value) {
      std::uint8_t has = 0;
      get(has);
      if (has > 1) corrupt("a flag that is neither 0 nor 1");
      if (has) {
        v.emplace();
        get(*v);
      } else {
        v.reset();
      }
    } else if constexpr (IsUnorderedSet<T>::value) {
      std::vector<typename T::key_type> sorted;
      get(sorted);
      v.clear();
      v.insert(sorted.begin(), sorted.end());
    } else {
      static_assert(kRaw<T, StateReader>, "a field the checkpoint archive cannot load");
      raw(&v, sizeof(T));
      if constexpr (std::is_same_v<T, bool>) {
        std::uint8_t byte = 0;
        std::memcpy(&byte, &v, 1);
        if (byte > 1) corrupt("a flag that is neither 0 nor 1");
      }
    }
  }

  std::string_view bytes_;
  std::size_t at_ = 0;
  std::string where_;
};

// What `fdem solve`'s run driver (run.cpp) keeps between steps besides the Simulation: the
// samples written so far (energy.csv, impactor.csv rewrite them whole), the frames listed in
// frames.pvd and cracks.pvd, when the next frame is due, the progress line's last tenth, and the
// wall time of the segments before (run.json sums them).
struct RunDriverState {
  std::vector<EnergySample> energy;
  std::vector<ImpactorSample> impactor;
  std::vector<std::pair<double, std::string>> frames, cracks;
  double next_output = 0.0;  // s
  std::int32_t logged_decile = 0;
  double wall_seconds = 0.0;      // s, of the segments before this one
  std::int32_t segments = 0;      // runs (the first and its restarts) that wrote a checkpoint
  double checkpoint_every = 0.0;  // s of wall time: a restart without its own keeps this one

  template <class Archive>
  void serializeState(Archive& ar) {
    ar.io(energy, impactor, frames, cracks, next_output, logged_decile, wall_seconds, segments,
          checkpoint_every);
  }
};

// Which run a checkpoint belongs to: the run is continued only on the same scene and mesh files.
struct CheckpointIdentity {
  std::string fdem_version;
  std::string scene_sha256;
  std::string mesh_sha256;
};

// A checkpoint's header, readable without loading it.
struct CheckpointInfo {
  std::uint32_t format = 0;
  CheckpointIdentity identity;
  double time = 0.0;  // s, simulated
  std::int64_t steps = 0;
  std::uint64_t joints = 0, couples = 0, nodes = 0;  // at that time, for messages and tests
};

// The checkpoint's bytes: magic, format, identity, the simulation's sections (model, contact,
// fracture, integrator, simulation) and the driver's (empty without one), and a SHA-256 of all
// that. Non-const: serializeState walks the fields through the same code that loads them.
std::string encodeCheckpoint(const CheckpointIdentity& identity, Simulation& sim,
                             RunDriverState* driver);
// Loads bytes of encodeCheckpoint into sim (built from the same scene and mesh, not stepped) and
// driver (may be null: its section is then skipped). InputError naming `where` for bytes that
// are not a checkpoint, of another format, corrupt (the checksum), of another scene or mesh than
// `expected` says, or of another model (element or facet counts, the time step).
CheckpointInfo decodeCheckpoint(std::string_view bytes, const std::string& where,
                                const CheckpointIdentity& expected, Simulation& sim,
                                RunDriverState* driver);
// The header of a checkpoint file, checked as decodeCheckpoint checks it but for the identity.
CheckpointInfo readCheckpointInfo(const std::filesystem::path& file);
// encodeCheckpoint into file: written to a temporary in its folder, flushed to disk (fsync),
// renamed over file and the folder flushed, so that a kill at any moment leaves the previous
// checkpoint or this one, whole.
void writeCheckpoint(const std::filesystem::path& file, const CheckpointIdentity& identity,
                     Simulation& sim, RunDriverState* driver);
CheckpointInfo readCheckpoint(const std::filesystem::path& file, const CheckpointIdentity& expected,
                              Simulation& sim, RunDriverState* driver);

}  // namespace fdem::solver

// Simulation checkpoints: the whole state in a small binary format (little-endian, versioned),
// written after frames (output.checkpoint_every) so that an interrupted or diverged run can
// continue (`--resume`).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <type_traits>

#include <zlib.h>

#include <fmt/format.h>

#include "core/byte_stream.h"
#include "io/atomic_file.h"
#include "sim/simulation.h"

namespace molten {
namespace {

constexpr char kMagic[8] = {'M', 'O', 'L', 'T', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t kVersion = 4;  // 2: model state (SPH boundary and warm starts) at the end;
                                       // 3: emitters keep the volume asked for;
                                       // 4: a CRC-32 of all preceding bytes closes the file

// zlib's crc32 takes a uInt length: longer spans go in pieces.
std::uint32_t crc32Of(std::uint32_t crc, std::string_view bytes) {
  constexpr std::size_t kPiece = std::size_t(1) << 30;
  for (std::size_t at = 0; at < bytes.size(); at += kPiece) {
    const std::size_t n = std::min(kPiece, bytes.size() - at);
    crc = std::uint32_t(crc32(crc, reinterpret_cast<const Bytef*>(bytes.data() + at), uInt(n)));
  }
  return crc;
}

std::uint32_t checksum(std::string_view bytes) { return crc32Of(std::uint32_t(crc32(0L, Z_NULL, 0)), bytes); }

// A checkpoint's CRC guards against damage, not against a file written to pass it: what the
// run would index or divide by is checked as well (allFinite, core/vec.h, and below).

/// Ids distinct and below the next id to hand out.
bool idsValid(std::vector<std::uint32_t> ids, std::uint32_t nextId) {
  std::sort(ids.begin(), ids.end());
  return std::adjacent_find(ids.begin(), ids.end()) == ids.end() && (ids.empty() || ids.back() < nextId);
}

/// Springs sorted by (i, j), i < j < n, rest lengths finite and >= 0.
bool springsValid(const SpringStore& s, std::size_t n) {
  for (std::size_t k = 0; k < s.key.size(); ++k) {
    const std::uint64_t i = s.key[k] >> 32, j = s.key[k] & 0xffffffffu;
    if (!(i < j && j < n) || (k > 0 && !(s.key[k - 1] < s.key[k])) || !(std::isfinite(s.restLength[k]) && s.restLength[k] >= 0.0))
      return false;
  }
  return true;
}

}  // namespace

template <int D>
void Simulation<D>::writeCheckpoint(ByteWriter& w) const {
  const ParticleSet<D>& p = particles_;
  w.pod(kMagic);
  w.pod(kVersion);
  w.pod<std::uint32_t>(D);
  w.pod(time_);
  w.pod<std::int32_t>(frame_);
  w.pod<std::int64_t>(steps_);
  w.array(p.positions());
  w.array(p.velocities());
  w.array(p.previousPositions());
  w.array(p.masses());
  w.array(p.ages());
  w.array(p.ids());
  w.pod<std::uint32_t>(p.nextId());
  w.pod<std::uint64_t>(p.attributes().size());
  for (const Attribute& a : p.attributes()) {
    w.text(a.name);
    w.pod(a.defaultValue);
    w.array(std::span<const float>(a.values));
  }
  w.array(std::span<const std::uint64_t>(p.springs().key));
  w.array(std::span<const double>(p.springs().restLength));
  w.pod<std::uint64_t>(emitters_.size());
  for (const Emitter<D>& e : emitters_) w.pod(e.state());
  w.pod<std::uint64_t>(colliders_.size());
  for (const Collider<D>& c : colliders_) {
    w.pod(c.point);
    w.pod(c.pointB);
  }
  // The solver state a model carries between steps (SPH: boundary, warm starts), one byte array:
  // a model that writes into a ByteWriter is measured by a first pass that only counts.
  std::visit([&](const auto& m) {
    if constexpr (requires { m.saveState(w); }) {
      ByteWriter count = ByteWriter::counter();
      m.saveState(count);
      w.pod<std::uint64_t>(count.size());
      m.saveState(w);
    } else {
      w.pod<std::uint64_t>(0);
    }
  }, model_);
}

template <int D>
std::string Simulation<D>::saveCheckpoint() const {
  ByteWriter w;
  writeCheckpoint(w);
  w.pod(checksum(w.out));
  return std::move(w.out);
}

template <int D>
Status Simulation<D>::streamCheckpoint(const std::string& file, const std::string& name) const {
  FileWriter out(file, name);
  std::uint32_t crc = std::uint32_t(crc32(0L, Z_NULL, 0));
  ByteWriter w([&](std::string_view bytes) {
    crc = crc32Of(crc, bytes);
    out.write(bytes);
  });
  writeCheckpoint(w);
  w.flush();
  out.write({reinterpret_cast<const char*>(&crc), sizeof(crc)});
  return out.close();
}

template <int D>
Status Simulation<D>::loadCheckpoint(std::string_view bytes, const std::string& what, bool modelState) {
  auto bad = [&](const char* why) { return Error{fmt::format("{}: not a usable checkpoint ({})", what, why)}; };
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) return bad("bad magic");
  ByteReader r(bytes.substr(sizeof(kMagic)));
  std::uint32_t version = 0, dim = 0, nextId = 0;
  std::int32_t frame = 0;
  std::int64_t steps = 0;
  double time = 0.0;
  if (!r.pod(version) || version < 1 || version > kVersion) return bad("unknown version");
  if (version >= 4) {  // verify the whole file before trusting any count in it
    std::uint32_t stored = 0;
    if (bytes.size() < sizeof(kMagic) + 2 * sizeof(stored)) return bad("truncated");
    std::memcpy(&stored, bytes.data() + bytes.size() - sizeof(stored), sizeof(stored));
    bytes.remove_suffix(sizeof(stored));
    if (checksum(bytes) != stored) return bad("checksum mismatch: the file is damaged");
    r = ByteReader(bytes.substr(sizeof(kMagic)));
    r.pod(version);
  }
  if (!r.pod(dim) || dim != D) return bad("dimension differs from the scene");
  if (!r.pod(time) || !r.pod(frame) || !r.pod(steps)) return bad("truncated");
  std::vector<Vec<D>> x, v, prev;
  std::vector<double> mass;
  std::vector<float> age;
  std::vector<std::uint32_t> id;
  if (!r.array(x) || !r.array(v) || !r.array(prev) || !r.array(mass) || !r.array(age) || !r.array(id) ||
      !r.pod(nextId))
    return bad("truncated particle data");
  const std::size_t n = x.size();
  // Previous positions are absent where the model keeps none (ParticleSet::keepPreviousPositions).
  if (v.size() != n || (prev.size() != n && !prev.empty()) || mass.size() != n || age.size() != n || id.size() != n)
    return bad("inconsistent particle arrays");
  if (!std::isfinite(time) || time < 0.0 || frame < 0 || steps < 0) return bad("bad time or frame");
  if (!allFinite(x) || !allFinite(v) || !allFinite(prev) || !allFinite(age) ||
      !std::all_of(mass.begin(), mass.end(), [](double m) { return std::isfinite(m) && m > 0.0; }))
    return bad("non-finite particle data or a mass <= 0");
  if (!idsValid(id, nextId)) return bad("particle ids repeated or beyond the next id");
  ParticleSet<D> p;
  p.keepPreviousPositions(!prev.empty());
  p.reserve(n);
  for (std::size_t i = 0; i < n; ++i) p.addWithId(x[i], v[i], mass[i], id[i]);
  if (!prev.empty()) std::copy(prev.begin(), prev.end(), p.previousPositions().begin());
  for (std::size_t i = 0; i < n; ++i) p.ages()[i] = age[i];
  std::uint64_t attributes = 0;
  if (!r.pod(attributes)) return bad("truncated attributes");
  for (std::uint64_t k = 0; k < attributes; ++k) {
    std::vector<char> name;
    float def = 0.0f;
    std::vector<float> values;
    if (!r.array(name) || !r.pod(def) || !r.array(values) || values.size() != n) return bad("bad attribute");
    if (!std::isfinite(def) || !allFinite(values)) return bad("non-finite attribute values");
    auto dst = p.addAttribute(std::string(name.begin(), name.end()), def);
    std::copy(values.begin(), values.end(), dst.begin());
  }
  if (!r.array(p.springs().key) || !r.array(p.springs().restLength) ||
      p.springs().key.size() != p.springs().restLength.size() || !springsValid(p.springs(), n))
    return bad("bad springs");
  std::uint64_t emitters = 0, colliders = 0;
  if (!r.pod(emitters) || emitters != emitters_.size()) return bad("emitters differ from the scene");
  std::vector<typename Emitter<D>::State> states(emitters);
  struct StateBefore3 {  // Emitter::State before checkpoint version 3 (no volume asked for)
    bool filled = false;
    double owed = 0.0;
    std::uint64_t emitted = 0;
    std::uint32_t layerCounter = 0;
  };
  for (auto& s : states) {
    if (version >= 3) {
      if (!r.pod(s)) return bad("truncated emitters");
      continue;
    }
    StateBefore3 old;
    if (!r.pod(old)) return bad("truncated emitters");
    s.filled = old.filled;
    s.owed = old.owed;
    s.emitted = old.emitted;
    s.layerCounter = old.layerCounter;
    s.requested = double(old.emitted);
  }
  for (const auto& s : states)
    if (!std::isfinite(s.owed) || s.owed < -1.0 || !std::isfinite(s.requested) || s.requested < 0.0)
      return bad("bad emitter state");
  if (!r.pod(colliders) || colliders != colliders_.size()) return bad("colliders differ from the scene");
  std::vector<std::pair<Vec<D>, Vec<D>>> placed(colliders);
  for (auto& c : placed) {
    if (!r.pod(c.first) || !r.pod(c.second)) return bad("truncated colliders");
    if (!allFinite(std::array{c.first, c.second})) return bad("non-finite collider placement");
  }
  std::vector<char> model;
  if (version >= 2 && !r.array(model)) return bad("truncated model state");
  if (!r.done()) return bad("trailing bytes");
  bool modelOk = true;
  std::visit([&](auto& m) {
    if constexpr (requires { m.loadState(std::string_view{}, p, std::size_t{}); })
      if (modelState)
        modelOk = m.loadState(std::string_view(model.data(), model.size()), p, colliders_.size());
  }, model_);
  if (!modelOk) return bad("model state does not match the particles");
  // Everything parsed: commit.
  p.reserveIds(nextId);  // ids of removed particles are never handed out again
  particles_ = std::move(p);
  particles_.keepPreviousPositions(modelUsesPreviousPositions());
  for (std::size_t k = 0; k < emitters_.size(); ++k) emitters_[k].restore(states[k]);
  for (std::size_t k = 0; k < colliders_.size(); ++k) {
    colliders_[k].point = placed[k].first;
    colliders_[k].pointB = placed[k].second;
  }
  time_ = time;
  frame_ = frame;
  steps_ = steps;
  std::visit([&](auto& model) {
    if constexpr (requires { model.restoreTime(time); }) model.restoreTime(time);
  }, model_);
  return okStatus();
}

template void Simulation<2>::writeCheckpoint(ByteWriter&) const;
template void Simulation<3>::writeCheckpoint(ByteWriter&) const;
template std::string Simulation<2>::saveCheckpoint() const;
template std::string Simulation<3>::saveCheckpoint() const;
template Status Simulation<2>::streamCheckpoint(const std::string&, const std::string&) const;
template Status Simulation<3>::streamCheckpoint(const std::string&, const std::string&) const;
template Status Simulation<2>::loadCheckpoint(std::string_view, const std::string&, bool);
template Status Simulation<3>::loadCheckpoint(std::string_view, const std::string&, bool);

}  // namespace molten

// A small mutation fuzzer for the scene-parser target, buildable with gcc (libFuzzer needs clang):
// seeds are mutated by byte flips, insertions, erasures, splices of other seeds, JSON-aware value
// and key replacements, deep nesting, long strings, non-UTF-8 bytes and extreme numbers. Inputs
// that are accepted, or rejected with an error not seen before, join the pool (a poor man's coverage
// feedback: a new message is a new check reached). A fixed RNG seed and a fixed number of runs make
// a run deterministic, so it can be a ctest test. A crash or a broken contract leaves the input in
// --crash-dir; an input running longer than --timeout seconds is written there and the run exits.
//
// Usage: fuzz_scene_driver [--runs N] [--seed S] [--max-depth D] [--max-len BYTES] [--timeout S]
//                          [--max-seconds S]
//                          [--crash-dir DIR] [--min-accepted-permille P] [--min-messages M]
//                          [--known-exception TEXT]...  (an escaped exception naming TEXT is counted,
//                                                        not a crash: an open finding)
//                          (SEED_FILE | SEED_DIR)...
//        fuzz_scene_driver --replay FILE...      (run files once each, e.g. a finding)
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_set>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/common_interface_defs.h>
#endif

#include "fuzz_scene.h"
#include "io/atomic_file.h"

namespace {

using Bytes = std::string;

// --- crash capture: the input being run, written out from a signal handler or sanitizer death ---
const char* gCurrentData = nullptr;
std::size_t gCurrentSize = 0;
std::string gCrashPath;                 // prepared before each run (no allocation in the handler)
std::atomic<std::uint64_t> gExecs{0};  // the watchdog's view of progress

void writeCurrentInput() {
  if (!gCurrentData || gCrashPath.empty()) return;
  const int fd = open(gCrashPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  std::size_t done = 0;
  while (done < gCurrentSize) {
    const ssize_t n = write(fd, gCurrentData + done, gCurrentSize - done);
    if (n <= 0) break;
    done += std::size_t(n);
  }
  close(fd);
  const char note[] = "fuzz_scene_driver: input written to ";
  (void)!write(2, note, sizeof(note) - 1);
  (void)!write(2, gCrashPath.c_str(), gCrashPath.size());
  (void)!write(2, "\n", 1);
}

void onFatalSignal(int sig) {
  writeCurrentInput();
  signal(sig, SIG_DFL);
  raise(sig);
}

void installCrashHandlers() {
  static std::vector<char> altStack(1 << 16);  // a stack overflow must still reach the handler
  stack_t ss{};
  ss.ss_sp = altStack.data();
  ss.ss_size = altStack.size();
  sigaltstack(&ss, nullptr);
  struct sigaction sa {};
  sa.sa_handler = onFatalSignal;
  sa.sa_flags = SA_ONSTACK;
#if defined(__SANITIZE_ADDRESS__)
  // The sanitizers report faults themselves (with the stack) and then call this back.
  __sanitizer_set_death_callback(writeCurrentInput);
  sigaction(SIGABRT, &sa, nullptr);
#else
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) sigaction(sig, &sa, nullptr);
#endif
}

// --- deterministic randomness (std distributions differ between standard libraries) ---
struct Rng {
  std::uint64_t state;
  std::uint64_t next() {  // splitmix64
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : std::size_t(next() % n); }
  bool chance(int percent) { return below(100) < std::size_t(percent); }
};

const std::vector<std::string> kValues = {
    "0", "-0", "1", "-1", "2", "3", "0.5", "1e-300", "5e-324", "1e300", "1.7976931348623157e308",
    "1e309", "-1e309", "1e999", "2147483647", "2147483648", "-2147483648", "-2147483649",
    "4294967295", "4294967296", "9223372036854775807", "9223372036854775808", "-9223372036854775809",
    "18446744073709551615", "18446744073709551616", "1e7", "10000001", "100000", "100001", "1e-7",
    "1e-12", "0.49999", "true", "false", "null", "\"\"", "\"x\"", "\"clavet\"", "\"sph\"",
    "\"seed_field\"", "\"box\"", "\"sphere\"", "\"cylinder\"", "\"nozzle\"", "\"vent\"", "\"plane\"",
    "\"capsule\"", "\"mesh\"", "\"heightfield\"", "\"ply\"", "\"vdb\"", "\"temperature\"", "\"age\"",
    "\"basalt_mauna_loa_1984\"", "\"honey\"", "\"/\"", "\"..\"", "\"\\u0000\"", "\"\\ud800\"",
    "[]", "{}", "[0]", "[0,0]", "[0,0,0]", "[1,2,3,4]", "[-1e308,1e308,0]", "[[0,1],[1,0]]",
    "[[1,2],[0,1]]", "[[0,0]]", "[[]]", "[{}]", "{\"a\":1}", "[\"x\"]"};

const std::vector<std::string> kNonUtf8 = {"\xff", "\xfe\xff", "\xc0\x80", "\xed\xa0\x80",
                                           "\xf4\x90\x80\x80", "\xe2\x82", "\x80", "\xc3"};

bool isValueEnd(char c) { return c == ',' || c == '}' || c == ']' || c == '\n' || c == ' '; }

// End (one past) of the JSON value starting at `at`, by bracket counting; npos when unbalanced.
std::size_t valueEnd(const Bytes& s, std::size_t at) {
  if (at >= s.size()) return Bytes::npos;
  if (s[at] == '"') {
    for (std::size_t k = at + 1; k < s.size(); ++k) {
      if (s[k] == '\\') ++k;
      else if (s[k] == '"') return k + 1;
    }
    return Bytes::npos;
  }
  if (s[at] == '{' || s[at] == '[') {
    int depth = 0;
    bool inString = false;
    for (std::size_t k = at; k < s.size(); ++k) {
      const char c = s[k];
      if (inString) {
        if (c == '\\') ++k;
        else if (c == '"') inString = false;
      } else if (c == '"') inString = true;
      else if (c == '{' || c == '[') ++depth;
      else if ((c == '}' || c == ']') && --depth == 0) return k + 1;
    }
    return Bytes::npos;
  }
  std::size_t k = at;
  while (k < s.size() && !isValueEnd(s[k])) ++k;
  return k;
}

// Start of a random value: just after a ':' (an object member) followed by optional spaces.
std::size_t randomValueStart(const Bytes& s, Rng& rng) {
  std::vector<std::size_t> colons;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s[k] == ':') colons.push_back(k);
  if (colons.empty()) return Bytes::npos;
  std::size_t at = colons[rng.below(colons.size())] + 1;
  while (at < s.size() && s[at] == ' ') ++at;
  return at < s.size() ? at : Bytes::npos;
}

std::size_t randomChar(const Bytes& s, char c, Rng& rng) {
  std::vector<std::size_t> at;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s[k] == c) at.push_back(k);
  return at.empty() ? Bytes::npos : at[rng.below(at.size())];
}

Bytes deepValue(std::size_t depth, Rng& rng) {
  if (rng.chance(50)) return Bytes(depth, '[') + (rng.chance(50) ? "0" : "") + Bytes(depth, ']');
  Bytes v;
  for (std::size_t k = 0; k < depth; ++k) v += "{\"a\":";
  v += "1";
  return v + Bytes(depth, '}');
}

Bytes longString(Rng& rng) {
  const std::size_t n = std::size_t(1) << (8 + rng.below(8));  // 256 .. 32 Ki characters
  const char* pieces[] = {"a", "\\\\", "\\u0041", "\\ud83d\\ude00", ".", "/"};
  const char* piece = pieces[rng.below(std::size(pieces))];
  Bytes v = "\"";
  while (v.size() < n) v += piece;
  return v + "\"";
}

class Mutator {
 public:
  Mutator(const std::vector<Bytes>& seeds, std::size_t maxDepth, std::size_t maxLen)
      : seeds_(seeds), maxDepth_(maxDepth), maxLen_(maxLen) {
    for (const Bytes& s : seeds)  // the key names of the seeds, for inserted members
      for (std::size_t k = 0; (k = s.find('"', k)) != Bytes::npos;) {
        const std::size_t end = s.find('"', k + 1);
        if (end == Bytes::npos) break;
        if (end + 1 < s.size() && s[end + 1] == ':') keys_.insert(s.substr(k, end - k + 1));
        k = end + 1;
      }
  }

  void mutate(Bytes& s, Rng& rng) const {
    const std::size_t rounds = 1 + rng.below(rng.chance(70) ? 2 : 6);
    for (std::size_t r = 0; r < rounds; ++r) once(s, rng);
    if (s.size() > maxLen_) s.resize(maxLen_);
  }

 private:
  void once(Bytes& s, Rng& rng) const {
    const std::size_t pos = rng.below(s.size() + 1);
    // About half of the draws are JSON-aware (cases 7 to 12 and the default), so that most mutants
    // still parse as JSON and reach the scene checks.
    switch (rng.below(24)) {
      case 0:  // bit flip
        if (!s.empty()) s[pos % s.size()] ^= char(1u << rng.below(8));
        break;
      case 1: {  // an interesting byte
        const char bytes[] = {'"', '\\', '{', '}', '[', ']', ',', ':', '0', '-', 'e', '.', '\0', '\x7f'};
        if (!s.empty()) s[pos % s.size()] = bytes[rng.below(sizeof(bytes))];
        break;
      }
      case 2: {  // random bytes inserted
        Bytes b(1 + rng.below(8), '\0');
        for (char& c : b) c = char(rng.below(256));
        s.insert(pos, b);
        break;
      }
      case 3:  // erase a range
        if (!s.empty()) s.erase(pos % s.size(), 1 + rng.below(std::max<std::size_t>(1, s.size() / 8)));
        break;
      case 4: {  // duplicate a range
        if (s.empty()) break;
        const std::size_t from = rng.below(s.size());
        const Bytes chunk = s.substr(from, 1 + rng.below(64));
        s.insert(rng.below(s.size() + 1), chunk);
        break;
      }
      case 5: {  // splice: a piece of another seed
        const Bytes& other = seeds_[rng.below(seeds_.size())];
        const std::size_t from = rng.below(other.size());
        s.insert(pos, other.substr(from, 1 + rng.below(256)));
        break;
      }
      case 6: {  // crossover: this input's head, another seed's tail
        const Bytes& other = seeds_[rng.below(seeds_.size())];
        s = s.substr(0, pos) + other.substr(rng.below(other.size()));
        break;
      }
      case 7: case 8: case 9: case 14: case 15: case 16: case 17: case 18:
        // a member's value replaced by an interesting one (valid JSON stays valid)
        replaceValue(s, rng, kValues[rng.below(kValues.size())]);
        break;
      case 10: case 19: case 20: {  // a member inserted (a known key with an interesting value, or a duplicate)
        const std::size_t brace = randomChar(s, '{', rng);
        if (brace == Bytes::npos || keys_.empty()) break;
        auto key = keys_.begin();
        std::advance(key, long(rng.below(keys_.size())));
        s.insert(brace + 1, *key + ":" + kValues[rng.below(kValues.size())] + ",");
        break;
      }
      case 11:  // deep nesting, up to the depth bound
        replaceValue(s, rng, deepValue(1 + rng.below(maxDepth_), rng));
        break;
      case 12:  // a long string
        replaceValue(s, rng, longString(rng));
        break;
      case 13: {  // non-UTF-8 bytes inside a string
        const std::size_t quote = randomChar(s, '"', rng);
        if (quote != Bytes::npos) s.insert(quote + 1, kNonUtf8[rng.below(kNonUtf8.size())]);
        break;
      }
      case 21: case 22: {  // a member's value replaced by another member's value (types mix)
        const std::size_t from = randomValueStart(s, rng);
        const std::size_t end = from == Bytes::npos ? from : valueEnd(s, from);
        if (end != Bytes::npos && end > from && end - from < 4096) replaceValue(s, rng, s.substr(from, end - from));
        break;
      }
      default: {  // a long array (rate_keys, keyframes, vectors)
        Bytes v = "[";
        const std::size_t n = std::size_t(1) << rng.below(11);
        const bool pairs = rng.chance(50);
        for (std::size_t k = 0; k < n; ++k) {
          if (k) v += ',';
          if (pairs) v += '[';
          v += std::to_string(k);
          if (pairs) v += ",1]";
        }
        v += ']';
        replaceValue(s, rng, v);
      }
    }
  }

  static void replaceValue(Bytes& s, Rng& rng, const Bytes& value) {
    const std::size_t at = randomValueStart(s, rng);
    if (at == Bytes::npos) return;
    const std::size_t end = valueEnd(s, at);
    if (end == Bytes::npos || end < at) return;
    s.replace(at, end - at, value);
  }

  const std::vector<Bytes>& seeds_;
  std::set<Bytes> keys_;  // ordered: the same key for the same random draw on every platform
  std::size_t maxDepth_, maxLen_;
};

// An error message with numbers and quoted text folded, so that "emitters[3].radius: must be > 0
// (got -2)" and "emitters[0].radius: must be > 0 (got -7)" count as one check.
std::string messageClass(const std::string& m) {
  std::string out;
  bool quoted = false;
  for (char c : m) {
    if (c == '"') {
      quoted = !quoted;
      out += '"';
    } else if (quoted) {
      continue;
    } else if (std::isdigit(static_cast<unsigned char>(c))) {
      if (out.empty() || out.back() != '#') out += '#';
    } else {
      out += c;
    }
    if (out.size() >= 120) break;
  }
  return out;
}

Bytes readFile(const std::filesystem::path& p) {
  auto bytes = molten::readFileBytes(p.string());
  if (!bytes) std::fprintf(stderr, "%s\n", bytes.error().message.c_str());
  return bytes ? std::move(*bytes) : Bytes();
}

std::vector<std::filesystem::path> seedFiles(const std::vector<std::string>& args) {
  std::vector<std::filesystem::path> files;
  for (const std::string& a : args) {
    if (std::filesystem::is_directory(a)) {
      std::vector<std::filesystem::path> dir;
      for (const auto& e : std::filesystem::directory_iterator(a))
        if (e.is_regular_file() && e.path().extension() == ".json") dir.push_back(e.path());
      std::sort(dir.begin(), dir.end());  // directory order is not deterministic
      files.insert(files.end(), dir.begin(), dir.end());
    } else {
      files.emplace_back(a);
    }
  }
  return files;
}

struct Options {
  std::uint64_t runs = 100000, seed = 1;
  std::size_t maxDepth = 200, maxLen = 1 << 16;
  double timeout = 10.0, maxSeconds = 0.0;
  std::string crashDir = ".";
  int minAcceptedPermille = 0, minMessages = 0;
  bool replay = false;
  std::vector<std::string> inputs, knownExceptions;
};

Options parseOptions(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&]() -> std::string {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "fuzz_scene_driver: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++k];
    };
    if (a == "--runs") o.runs = std::stoull(next());
    else if (a == "--seed") o.seed = std::stoull(next());
    else if (a == "--max-depth") o.maxDepth = std::stoull(next());
    else if (a == "--max-len") o.maxLen = std::stoull(next());
    else if (a == "--timeout") o.timeout = std::stod(next());
    else if (a == "--max-seconds") o.maxSeconds = std::stod(next());
    else if (a == "--crash-dir") o.crashDir = next();
    else if (a == "--min-accepted-permille") o.minAcceptedPermille = std::stoi(next());
    else if (a == "--min-messages") o.minMessages = std::stoi(next());
    else if (a == "--replay") o.replay = true;
    else if (a == "--known-exception") o.knownExceptions.push_back(next());
    else if (a.rfind("--", 0) == 0) {
      std::fprintf(stderr, "fuzz_scene_driver: unknown option %s\n", a.c_str());
      std::exit(2);
    } else o.inputs.push_back(a);
  }
  if (o.inputs.empty()) {
    std::fprintf(stderr, "fuzz_scene_driver: give seed files or directories\n");
    std::exit(2);
  }
  if (o.maxDepth == 0) o.maxDepth = 1;
  return o;
}

// Exits the process when one input runs longer than the timeout (a hang is a finding).
void startWatchdog(double timeout) {
  std::thread([timeout] {
    std::uint64_t seen = gExecs.load();
    auto since = std::chrono::steady_clock::now();
    while (true) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      const std::uint64_t now = gExecs.load();
      if (now != seen) {
        seen = now;
        since = std::chrono::steady_clock::now();
      } else if (std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count() > timeout) {
        std::fprintf(stderr, "fuzz_scene_driver: input %llu ran longer than %.0f s\n",
                     static_cast<unsigned long long>(now), timeout);
        writeCurrentInput();
        std::_Exit(3);
      }
    }
  }).detach();
}

molten::fuzz::Verdict runOne(const Bytes& input, std::uint64_t exec, const std::string& crashDir) {
  gCrashPath = crashDir + "/crash-" + std::to_string(exec) + ".json";
  gCurrentData = input.data();
  gCurrentSize = input.size();
  const molten::fuzz::Verdict v =
      molten::fuzz::validateSceneBytes(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
  gExecs.fetch_add(1);
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parseOptions(argc, argv);
  std::filesystem::create_directories(o.crashDir);
  installCrashHandlers();
  startWatchdog(o.timeout);
  std::vector<Bytes> seeds;
  for (const auto& f : seedFiles(o.inputs)) seeds.push_back(readFile(f));
  seeds.erase(std::remove_if(seeds.begin(), seeds.end(), [](const Bytes& s) { return s.empty(); }), seeds.end());
  if (seeds.empty()) {
    std::fprintf(stderr, "fuzz_scene_driver: no non-empty seed files\n");
    return 2;
  }
  if (o.replay) {
    for (std::size_t k = 0; k < seeds.size(); ++k) {
      const molten::fuzz::Verdict v = runOne(seeds[k], k, o.crashDir);
      const char* what = v.outcome == molten::fuzz::Outcome::Escaped ? "escaped: " : "";
      std::printf("%s%s\n", what, v.outcome == molten::fuzz::Outcome::Accepted ? "accepted" : v.message.c_str());
    }
    return 0;
  }

  Rng rng{o.seed};
  const Mutator mutator(seeds, o.maxDepth, o.maxLen);
  std::vector<Bytes> pool = seeds;
  std::unordered_set<std::string> messages;
  std::uint64_t accepted = 0, invalidJson = 0, rejected = 0, tooDeep = 0, multiLine = 0, knownEscapes = 0;
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t runs = 0;
  for (std::uint64_t exec = 0; exec < o.runs; ++exec, runs = exec) {
    // A time limit makes the count, not the sequence, depend on the machine (not for ctest).
    if (o.maxSeconds > 0.0 && exec % 1024 == 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > o.maxSeconds)
      break;
    // Half the mutants start from a seed, so the pool's errors do not pile up in every input.
    Bytes input = exec < seeds.size() ? seeds[exec]
                  : rng.chance(50) ? seeds[rng.below(seeds.size())] : pool[rng.below(pool.size())];
    if (exec >= seeds.size()) mutator.mutate(input, rng);
    if (molten::fuzz::nestingDepth(reinterpret_cast<const std::uint8_t*>(input.data()), input.size()) > o.maxDepth) {  // counted as a run, not executed
      ++tooDeep;
      continue;
    }
    const molten::fuzz::Verdict v = runOne(input, exec, o.crashDir);
    bool keep = false;
    if (v.outcome == molten::fuzz::Outcome::Escaped) {
      const bool isKnown = std::any_of(o.knownExceptions.begin(), o.knownExceptions.end(),
                                       [&](const std::string& k) { return v.message.find(k) != std::string::npos; });
      if (!isKnown) {
        std::fprintf(stderr, "fuzz_scene_driver: exception escaped loadScene: %s\n", v.message.c_str());
        std::abort();  // the handler writes the input
      }
      ++knownEscapes;
      continue;
    }
    if (v.outcome == molten::fuzz::Outcome::Accepted) {
      ++accepted;
      keep = rng.chance(50);
    } else {
      const bool json = v.outcome == molten::fuzz::Outcome::InvalidJson;
      ++(json ? invalidJson : rejected);
      if (v.message.find('\n') != std::string::npos && multiLine++ == 0)
        std::ofstream(o.crashDir + "/multiline-" + std::to_string(exec) + ".json", std::ios::binary) << input;
      // Syntax errors differ by position and character, not by the check that caught them.
      keep = messages.insert(messageClass(v.message.substr(v.message.find(':') + 1))).second &&
             (!json || rng.chance(2));
    }
    if (keep) {
      if (pool.size() < 4096) pool.push_back(std::move(input));
      else pool[seeds.size() + rng.below(pool.size() - seeds.size())] = std::move(input);
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::uint64_t executed = accepted + invalidJson + rejected + knownEscapes;
  std::printf("fuzz_scene_driver: %llu runs (%llu executed, %llu over depth %zu skipped) in %.1f s, %.0f exec/s\n",
              static_cast<unsigned long long>(runs), static_cast<unsigned long long>(executed),
              static_cast<unsigned long long>(tooDeep), o.maxDepth, seconds, double(executed) / seconds);
  std::printf("fuzz_scene_driver: accepted %llu, invalid JSON %llu, rejected by the scene checks %llu, "
              "%zu distinct messages, %llu of more than one line, pool %zu\n",
              static_cast<unsigned long long>(accepted), static_cast<unsigned long long>(invalidJson),
              static_cast<unsigned long long>(rejected), messages.size(),
              static_cast<unsigned long long>(multiLine), pool.size());
  if (knownEscapes > 0)
    std::printf("fuzz_scene_driver: %llu inputs hit a known open finding (--known-exception)\n",
                static_cast<unsigned long long>(knownEscapes));
  // The run proves something only if mutants get past the JSON syntax into the scene checks.
  if (executed == 0 || accepted * 1000 < std::uint64_t(o.minAcceptedPermille) * executed) {
    std::printf("fuzz_scene_driver: FAIL: accepted share below %d per mille\n", o.minAcceptedPermille);
    return 1;
  }
  if (int(messages.size()) < o.minMessages) {
    std::printf("fuzz_scene_driver: FAIL: fewer than %d distinct messages\n", o.minMessages);
    return 1;
  }
  return 0;
}

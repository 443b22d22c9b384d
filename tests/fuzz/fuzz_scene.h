#pragma once
// The scene-parser fuzz target (tests/fuzz/fuzz_scene.cpp), shared by libFuzzer and the gcc
// mutation driver (tests/fuzz/mutation_driver.cpp). docs/reliability.md says how to run both.
#include <cstddef>
#include <cstdint>
#include <string>

namespace molten::fuzz {

/// Escaped: an exception left loadScene (in `molten validate`: std::terminate).
enum class Outcome { Accepted, InvalidJson, Rejected, Escaped };

struct Verdict {
  Outcome outcome = Outcome::Rejected;
  std::string message;  ///< the error, or the escaped exception's what() ("" when accepted)
};

/// Loads `size` bytes as a scene file exactly as `molten validate FILE` does (loadScene on a file
/// that holds the bytes) and checks the parser's contract; a broken contract aborts. An escaping
/// exception is returned as Escaped, for the driver to judge (a crash unless it is a known one).
Verdict validateSceneBytes(const std::uint8_t* data, std::size_t size);

/// Deepest nesting of brackets outside strings. Both drivers skip inputs deeper than a bound (the
/// JSON layer recurses per level; that crash is known and handled apart, docs/reliability.md).
std::size_t nestingDepth(const std::uint8_t* data, std::size_t size);

}  // namespace molten::fuzz

/// libFuzzer's entry: inputs nested deeper than $MOLTEN_FUZZ_MAX_DEPTH (if set) are skipped; an
/// escaped exception aborts unless its message contains $MOLTEN_FUZZ_KNOWN_EXCEPTION (if set).
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

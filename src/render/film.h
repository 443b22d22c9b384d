#pragma once
// Films: a numbered PNG sequence encoded to MP4 (H.264, yuv420p) by the ffmpeg command-line tool,
// run without a shell (argument vector), its messages kept in a log file. The film is written
// under a temporary name and renamed, so a reader never sees half a film.
#include <string>

#include "core/result.h"

namespace molten {

/// Name of preview frame k's PNG: frame_0001.png (the printf pattern frame_%04d.png for ffmpeg).
std::string previewFrameName(int frame);

struct FilmSettings {
  std::string frameDirectory;       ///< holds frame_NNNN.png
  int firstFrame = 1;               ///< number of the first PNG
  int frameCount = 0;               ///< PNGs to encode, >= 1 (later ones, say from an older run, are left out)
  double fps = 24.0;                ///< frames per second, > 0
  int width = 0, height = 0;        ///< pixels of the PNGs, even (yuv420p needs 2x2 blocks)
  std::string output;               ///< the .mp4 to write
  std::string logFile;              ///< ffmpeg's messages go here
  std::string program = "ffmpeg";   ///< looked up on PATH
};

/// Encodes the film; returns its path. A missing ffmpeg is an error that says how to install it.
Result<std::string> encodeFilm(const FilmSettings& settings);

/// True if `program` is an executable file on PATH (or a path to one).
bool programOnPath(const std::string& program);

/// The error for a missing encoder, shared by the checks before and at encoding time.
Error encoderMissing(const std::string& program);

}  // namespace molten

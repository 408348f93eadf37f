#pragma once
// Every output file is written under a temporary name and renamed to its final name once
// complete, so a file at its final name is always whole (a crash or Ctrl-C leaves only the
// temporary name). One naming rule:
//   PartialPath("out/track.csv") = "out/track.csv.partial"
// except for writers that choose the format by the file's extension (FFmpeg's video
// containers), which keep it: PartialPathKeepingExtension("out/overlay.mp4") =
// "out/.overlay.partial.mp4". Images are encoded in memory first (WriteImageAtomically),
// so they take the common rule.
#include <opencv2/core.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace hdtrack {

std::string PartialPath(const std::string& path);
std::string PartialPathKeepingExtension(const std::string& path);

// Renames the finished `partial` file to `path` (Error naming both when it cannot).
void CommitPartialFile(const std::string& partial, const std::string& path);

// Writes `bytes` to PartialPath(path), then renames it to `path`. Error naming `path`
// (and the partial file, which is removed) when the folder is missing or the disk full.
void WriteFileAtomically(const std::string& path, std::string_view bytes);

// Encodes `image` in the format of `path`'s extension (cv::imencode, with `params`) and
// writes it atomically. Error naming `path` when the format is unknown or writing fails.
void WriteImageAtomically(const std::string& path, const cv::Mat& image, const std::vector<int>& params = {});

}  // namespace hdtrack

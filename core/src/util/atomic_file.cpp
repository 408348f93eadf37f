#include "hdtrack/core/util/atomic_file.h"

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "hdtrack/core/util/error.h"

namespace hdtrack {
namespace fs = std::filesystem;

std::string PartialPath(const std::string& path) { return path + ".partial"; }

std::string PartialPathKeepingExtension(const std::string& path) {
  const fs::path target(path);
  return (target.parent_path() / ("." + target.stem().string() + ".partial" + target.extension().string())).string();
}

void CommitPartialFile(const std::string& partial, const std::string& path) {
  std::error_code ec;
  fs::rename(partial, path, ec);
  if (ec) throw Error(path + ": cannot rename the finished file " + partial + " to it: " + ec.message());
}

void WriteFileAtomically(const std::string& path, std::string_view bytes) {
  const std::string partial = PartialPath(path);
  std::FILE* file = std::fopen(partial.c_str(), "wb");
  if (!file) {
    const fs::path parent = fs::path(path).parent_path();
    if (!parent.empty() && !fs::is_directory(parent))
      throw Error(path + ": cannot write: folder " + parent.string() + " does not exist");
    throw Error(path + ": cannot write (cannot create " + partial + ")");
  }
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
  if (std::fclose(file) != 0 || !written) {
    std::error_code ignored;
    fs::remove(partial, ignored);
    throw Error(path + ": error while writing " + partial + " (disk full?)");
  }
  CommitPartialFile(partial, path);
}

void WriteImageAtomically(const std::string& path, const cv::Mat& image, const std::vector<int>& params) {
  std::vector<unsigned char> encoded;
  bool ok = false;
  try {
    ok = cv::imencode(fs::path(path).extension().string(), image, encoded, params);
  } catch (const cv::Exception& e) {
    throw Error(path + ": cannot write the image: expected a .png, .jpg, ... path (" + e.err + ")");
  }
  if (!ok) throw Error(path + ": cannot write the image: expected a .png, .jpg, ... path");
  WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(encoded.data()), encoded.size()));
}

}  // namespace hdtrack

// BVH reader: a hand-rolled tokenizer over the whole file in memory. Numbers are
// read with std::from_chars (locale-free, no per-number stream overhead), which
// keeps a few-MB file well under the time of reading it from disk.
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/core/io/mocap.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>

namespace hdtrack {
namespace {

constexpr std::array<std::string_view, 6> kChannelNames = {
    "Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Walks the text line by line, token by token; tracks the line number for messages.
class Cursor {
 public:
  Cursor(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  [[nodiscard]] Error ErrorHere(const std::string& what) const { return ErrorAt(name_, line_, what); }
  int line() const { return line_; }
  bool AtEnd() const { return pos_ >= text_.size(); }
  std::size_t Remaining() const { return text_.size() - std::min(pos_, text_.size()); }

  // Skips spaces and tabs (and '\r') but not newlines.
  void SkipBlanks() {
    while (pos_ < text_.size() && IsSpace(text_[pos_])) ++pos_;
  }
  // Skips all whitespace including newlines.
  void SkipWhitespace() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
      } else if (!IsSpace(c)) {
        break;
      }
      ++pos_;
    }
  }
  bool AtLineEnd() {
    SkipBlanks();
    return pos_ >= text_.size() || text_[pos_] == '\n';
  }
  // Consumes the rest of the current line (and the newline); returns it trimmed.
  std::string_view RestOfLine() {
    SkipBlanks();
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    std::size_t end = pos_;
    while (end > start && IsSpace(text_[end - 1])) --end;
    return text_.substr(start, end - start);
  }
  // Next whitespace-separated token; braces are tokens of their own.
  std::string_view Token() {
    SkipWhitespace();
    const std::size_t start = pos_;
    if (pos_ < text_.size() && (text_[pos_] == '{' || text_[pos_] == '}')) {
      ++pos_;
      return text_.substr(start, 1);
    }
    while (pos_ < text_.size() && !IsSpace(text_[pos_]) && text_[pos_] != '\n' && text_[pos_] != '{' &&
           text_[pos_] != '}')
      ++pos_;
    return text_.substr(start, pos_ - start);
  }
  std::string_view PeekToken() {
    const std::size_t pos = pos_;
    const int line = line_;
    const std::string_view token = Token();
    pos_ = pos;
    line_ = line;
    return token;
  }
  void Expect(std::string_view expected) {
    const std::string_view token = Token();
    if (token != expected)
      throw ErrorHere("expected '" + std::string(expected) + "', found " + Describe(token));
  }
  // A number on the current line (does not cross a newline).
  double NumberOnLine(const char* what) {
    SkipBlanks();
    if (pos_ >= text_.size() || text_[pos_] == '\n') throw ErrorHere(std::string("expected ") + what + ", found end of line");
    return ParseNumber(what);
  }
  double Number(const char* what) {
    SkipWhitespace();
    if (pos_ >= text_.size()) throw ErrorHere(std::string("expected ") + what + ", found end of file");
    return ParseNumber(what);
  }
  int Integer(const char* what) {
    SkipWhitespace();
    const std::size_t start = pos_;
    int value = 0;
    const auto [end, ec] = std::from_chars(text_.data() + pos_, text_.data() + text_.size(), value);
    if (ec != std::errc() || (end < text_.data() + text_.size() && !IsSpace(*end) && *end != '\n')) {
      pos_ = start;
      throw ErrorHere(std::string("expected ") + what + " (a whole number), found " + Describe(Token()));
    }
    pos_ = static_cast<std::size_t>(end - text_.data());
    return value;
  }
  static std::string Describe(std::string_view token) {
    if (token.empty()) return "end of file";
    return "'" + std::string(token.substr(0, 40)) + "'";
  }

 private:
  double ParseNumber(const char* what) {
    const char* first = text_.data() + pos_;
    const char* last = text_.data() + text_.size();
    if (*first == '+') ++first;  // from_chars rejects a leading '+', BVH writers sometimes emit it
    double value = 0;
    const auto [end, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || (end < last && !IsSpace(*end) && *end != '\n')) {
      throw ErrorHere(std::string("expected ") + what + " (a number), found " + Describe(Token()));
    }
    if (!std::isfinite(value)) throw ErrorHere(std::string("expected ") + what + " (a finite number), found " + Describe(Token()));
    pos_ = static_cast<std::size_t>(end - text_.data());
    return value;
  }

  std::string_view text_;
  const std::string& name_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

int ChannelFromName(std::string_view name) {
  for (std::size_t c = 0; c < kChannelNames.size(); ++c)
    if (kChannelNames[c] == name) return static_cast<int>(c);
  return -1;
}

// Joint name after ROOT/JOINT: the rest of the line (names may contain spaces or
// ':'), without a trailing '{' some writers put on the same line.
std::string JointNameFromLine(Cursor& cursor, bool& brace_on_line) {
  std::string_view name = cursor.RestOfLine();
  brace_on_line = false;
  if (!name.empty() && name.back() == '{') {
    brace_on_line = true;
    name.remove_suffix(1);
    while (!name.empty() && IsSpace(name.back())) name.remove_suffix(1);
  }
  if (name.empty()) throw cursor.ErrorHere("expected a joint name");
  return std::string(name);
}

void ParseOffset(Cursor& cursor, BvhJoint& joint) {
  cursor.Expect("OFFSET");
  for (int axis = 0; axis < 3; ++axis) joint.offset[axis] = cursor.NumberOnLine("an OFFSET value");
  if (!cursor.AtLineEnd()) throw cursor.ErrorHere("expected 3 OFFSET values, found more");
}

void ParseChannels(Cursor& cursor, BvhJoint& joint, int& num_channels) {
  const int count = cursor.Integer("a channel count");
  if (count < 0 || count > 6) throw cursor.ErrorHere("expected a channel count of 0 to 6, found " + std::to_string(count));
  joint.first_channel = num_channels;
  for (int c = 0; c < count; ++c) {
    if (cursor.AtLineEnd())
      throw cursor.ErrorHere("CHANNELS declares " + std::to_string(count) + " channels but lists " + std::to_string(c));
    const std::string_view token = cursor.Token();
    const int channel = ChannelFromName(token);
    if (channel < 0)
      throw cursor.ErrorHere("unknown channel " + Cursor::Describe(token) +
                             " (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)");
    for (BvhChannel existing : joint.channels)
      if (static_cast<int>(existing) == channel) throw cursor.ErrorHere("channel " + std::string(token) + " listed twice");
    joint.channels.push_back(static_cast<BvhChannel>(channel));
  }
  if (!cursor.AtLineEnd()) throw cursor.ErrorHere("CHANNELS declares " + std::to_string(count) + " channels but lists more");
  num_channels += count;
}

// Parses "{ OFFSET .. CHANNELS .. (JOINT ..|End Site ..)* }" for the joint just named.
// Deeper nesting than any body needs is a malformed (or hostile) file; the limit
// keeps the recursion far from the stack's end.
constexpr int kMaxJointDepth = 256;

void ParseJointBody(Cursor& cursor, Bvh& bvh, int index, bool brace_already_read, int depth) {
  if (depth > kMaxJointDepth)
    throw cursor.ErrorHere("joints nested deeper than " + std::to_string(kMaxJointDepth) + " levels");
  if (!brace_already_read) cursor.Expect("{");
  ParseOffset(cursor, bvh.joints[index]);
  if (cursor.PeekToken() == "CHANNELS") {
    cursor.Token();
    ParseChannels(cursor, bvh.joints[index], bvh.num_channels);
  }
  for (;;) {
    const std::string_view token = cursor.Token();
    if (token == "}") return;
    if (token == "JOINT") {
      BvhJoint child;
      child.line = cursor.line();
      child.parent = index;
      bool brace = false;
      child.name = JointNameFromLine(cursor, brace);
      bvh.joints.push_back(std::move(child));
      ParseJointBody(cursor, bvh, static_cast<int>(bvh.joints.size()) - 1, brace, depth + 1);
    } else if (token == "End") {
      BvhJoint site;
      site.line = cursor.line();
      cursor.Expect("Site");
      site.parent = index;
      site.end_site = true;
      site.name = bvh.joints[index].name + "/End Site";
      cursor.Expect("{");
      ParseOffset(cursor, site);
      bvh.joints.push_back(std::move(site));
      cursor.Expect("}");
    } else if (token.empty() || token == "MOTION") {
      throw cursor.ErrorHere("missing '}' closing joint '" + bvh.joints[index].name + "' (line " +
                             std::to_string(bvh.joints[index].line) + ")");
    } else {
      throw cursor.ErrorHere("expected JOINT, End Site or '}' in joint '" + bvh.joints[index].name + "', found " +
                             Cursor::Describe(token));
    }
  }
}

void ParseHierarchy(Cursor& cursor, Bvh& bvh) {
  cursor.Expect("HIERARCHY");
  cursor.Expect("ROOT");
  BvhJoint root;
  root.line = cursor.line();
  bool brace = false;
  root.name = JointNameFromLine(cursor, brace);
  bvh.joints.push_back(std::move(root));
  ParseJointBody(cursor, bvh, 0, brace, 0);
  const std::string_view next = cursor.PeekToken();
  if (next == "ROOT" || next == "}") cursor.Token();  // so the message names the token's line
  if (next == "ROOT") throw cursor.ErrorHere("more than one ROOT is not supported");
  if (next == "}") throw cursor.ErrorHere("unbalanced '}' after the ROOT joint");
}

// "Frames: N" / "Frame Time: t" (the colon may be attached or separate).
void ParseMotionHeader(Cursor& cursor, Bvh& bvh) {
  cursor.Expect("MOTION");
  std::string_view token = cursor.Token();
  if (token == "Frames") cursor.Expect(":");
  else if (token != "Frames:") throw cursor.ErrorHere("expected 'Frames:', found " + Cursor::Describe(token));
  bvh.num_frames = cursor.Integer("the frame count");
  if (bvh.num_frames < 1)
    throw cursor.ErrorHere("frame count " + std::to_string(bvh.num_frames) + ": expected at least one frame");
  if (bvh.num_channels == 0) throw cursor.ErrorHere("the hierarchy declares no channels");
  cursor.Expect("Frame");
  token = cursor.Token();
  if (token == "Time") cursor.Expect(":");
  else if (token != "Time:") throw cursor.ErrorHere("expected 'Frame Time:', found " + Cursor::Describe(token));
  bvh.frame_time = cursor.Number("the frame time");
  // 10 kHz to one frame in 10 s: beyond that the value is not a frame time in seconds.
  if (!(bvh.frame_time >= 1e-4 && bvh.frame_time <= 10))
    throw cursor.ErrorHere("frame time " + std::to_string(bvh.frame_time) + ": expected seconds per frame, 0.0001 to 10");
}

void ParseMotion(Cursor& cursor, Bvh& bvh) {
  const std::size_t n = static_cast<std::size_t>(bvh.num_channels);
  // Grown as frames are read: a bogus frame count must not allocate gigabytes. Each
  // value takes at least two bytes ("0 "), which bounds the first reservation.
  bvh.motion.reserve(std::min(static_cast<std::size_t>(bvh.num_frames) * n, cursor.Remaining() / 2 + 1));
  cursor.RestOfLine();  // the rest of the Frame Time line
  for (int frame = 0; frame < bvh.num_frames; ++frame) {
    cursor.SkipWhitespace();  // blank lines between frames are tolerated
    if (cursor.AtEnd())
      throw cursor.ErrorHere("motion section truncated: found " + std::to_string(frame) + " of " +
                             std::to_string(bvh.num_frames) + " declared frames");
    if (frame == 0) bvh.motion_line = cursor.line();
    for (std::size_t c = 0; c < n; ++c) {
      if (cursor.AtLineEnd())
        throw cursor.ErrorHere("frame " + std::to_string(frame) + " has " + std::to_string(c) + " values, expected " +
                               std::to_string(n));
      bvh.motion.push_back(cursor.NumberOnLine("a channel value"));
    }
    if (!cursor.AtLineEnd())
      throw cursor.ErrorHere("frame " + std::to_string(frame) + " has more than the expected " + std::to_string(n) +
                             " values");
  }
  cursor.SkipWhitespace();
  if (!cursor.AtEnd())
    LogWarning(cursor.ErrorHere("ignoring motion lines after the " + std::to_string(bvh.num_frames) +
                                " declared frames").what());
}

}  // namespace

std::string_view BvhChannelName(BvhChannel channel) { return kChannelNames.at(static_cast<int>(channel)); }

int Bvh::FindJoint(std::string_view name) const {
  for (std::size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == name) return static_cast<int>(j);
  return -1;
}

Bvh ParseBvhText(std::string_view text, const std::string& name) {
  Bvh bvh;
  bvh.path = name;
  Cursor cursor(text, name);
  ParseHierarchy(cursor, bvh);
  ParseMotionHeader(cursor, bvh);
  ParseMotion(cursor, bvh);
  return bvh;
}

Bvh ParseBvh(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error(path + ": cannot open BVH file");
  std::string text(static_cast<std::size_t>(in.tellg()), '\0');
  in.seekg(0);
  if (!in.read(text.data(), static_cast<std::streamsize>(text.size()))) throw Error(path + ": read error");
  return ParseBvhText(text, path);
}

}  // namespace hdtrack

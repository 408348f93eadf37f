#pragma once
// Binary silhouettes of the cone-and-sphere body and the scoring path the tracker
// calls (paper section 5: sum of absolute differences between the rendered figure
// and the foreground, both binary).
//
// How a silhouette is made: the exact projected outline of every cone and of the
// head sphere is computed on the CPU (outline.h: vertices on the true outline,
// lens distortion applied to each vertex, chords within `tolerance_px`), and each
// outline is drawn as one flat polygon by OSMesa (llvmpipe, GL 3.3 core profile,
// one vertex buffer, many bodies per framebuffer). A pixel is on when its centre
// is inside some polygon (GL's rasterisation rule, no anti-aliasing).
//
// Beyond the paper (Options::colour_weight > 0): the polygons are drawn far to near,
// each with its body part as its value, and the cost adds the chromaticity scatter
// of the frame's pixels within each part (scoring_workers.h ColourScatter).
#include <memory>
#include <opencv2/core.hpp>
#include <span>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/tracking/pose_scorer.h"
#include "hdtrack/render/body_model.h"
#include "hdtrack/render/outline.h"

namespace hdtrack::render {

// Renders single silhouettes on the calling thread (it owns an OSMesa context):
// the scoring geometry at any resolution, for tests, synthetic masks and overlays.
class SilhouetteRenderer {
 public:
  // width, height: target size (0 = the camera's). The target covers the camera
  // image: target pixel (i, j) is the footprint of camera pixels scaled by
  // width / camera.width, height / camera.height.
  SilhouetteRenderer(const Camera& camera, const BodyShape& shape, int width = 0, int height = 0,
                     double tolerance_px = 0.1);
  ~SilhouetteRenderer();
  SilhouetteRenderer(const SilhouetteRenderer&) = delete;
  SilhouetteRenderer& operator=(const SilhouetteRenderer&) = delete;

  // CV_8U, 255 inside the figure, 0 outside. `mask` is reallocated only when its size differs.
  void Render(const Pose& pose, cv::Mat& mask);
  cv::Mat Render(const Pose& pose);
  // The same for given geometry, or for given polygons in target coordinates
  // (outline.h): each polygon is filled (triangulated from its centroid, so
  // star-shaped polygons are fine).
  void Render(const BodyGeometry& body, cv::Mat& mask);
  void RenderOutlines(const Outlines& outlines, cv::Mat& mask);
  const OutlineProjector& Projector() const;
  int Width() const;
  int Height() const;

 private:
  void Draw(const Outlines& outlines, bool star_fans, cv::Mat& mask);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One full-resolution silhouette (creates a context per call: use SilhouetteRenderer for many).
cv::Mat RenderSilhouette(const Camera& camera, const BodyShape& shape, const Pose& pose);

// Camera-resolution 0/255 mask -> scoring resolution: area-average (cv::INTER_AREA)
// then a scoring pixel is foreground when at least half its footprint is (>= 128).
void DownsampleMask(const cv::Mat& mask, int width, int height, cv::Mat& small);

// Sum over pixels of |a - b| / 255 for two 0/255 CV_8U masks of one size (SSE2 psadbw):
// the number of pixels where they differ.
long MaskSad(const cv::Mat& a, const cv::Mat& b);

// A scoring pixel the segmentation is unsure of (SilhouetteScorer::SetForeground).
inline constexpr uint8_t kUncertainForeground = 128;

class SilhouetteScorer : public PoseScorer {
 public:
  struct Options {
    int threads = 2;               // workers, one OSMesa context each (0 = one per hardware thread)
    // Workers as forked child processes (llvmpipe rasterises one context at a time per
    // process, so threads barely add up; processes do). Falls back to threads, with a
    // warning, when LP_NUM_THREADS is set non-zero or shared memory / fork fail. The
    // children ignore SIGINT and SIGTERM (the caller decides when to stop) and end with
    // the scorer or with the process. Construct the scorer on a thread that outlives it
    // while no other thread renders with OSMesa; call Score from one thread at a time.
    bool processes = true;
    double tolerance_px = 0.1;     // outline chord tolerance at scoring resolution
    int tiles_x = 4, tiles_y = 4;  // bodies per framebuffer (one glReadPixels each)
    // Colour-layout term (beyond the paper; 0 = the paper's binary silhouettes only):
    // the cost adds colour_weight x the chromaticity scatter of the frame's pixels
    // within each rendered body part about the part's own mean (scoring_workers.h
    // ColourScatter), so that the parts are laid over regions of one colour each
    // (clothes, skin) and a nearer part covers a farther one where the image says so.
    double colour_weight = 0;
  };

  SilhouetteScorer(const Camera& camera, const BodyShape& shape, int width = 160, int height = 120,
                   int threads = 2);
  SilhouetteScorer(const Camera& camera, const BodyShape& shape, int width, int height, const Options& options);
  ~SilhouetteScorer() override;
  SilhouetteScorer(const SilhouetteScorer&) = delete;
  SilhouetteScorer& operator=(const SilhouetteScorer&) = delete;

  // The frame's foreground: CV_8U 0/255 at the camera's full resolution, downsampled
  // with DownsampleMask. `uncertain` (empty, or 0/255 of the same size): the foreground pixels
  // whose class the segmentation is unsure of (seg::SegmentResult::uncertain); a scoring pixel
  // less than half of whose footprint is sure foreground is then uncertain
  // (kUncertainForeground) and costs nothing, covered or not. Throws hdtrack::Error when a
  // size or type is wrong.
  void SetForeground(const cv::Mat& mask, const cv::Mat& uncertain = cv::Mat());
  // The frame's colours for the colour-layout term: CV_8UC3 BGR at the camera's full
  // resolution, area-averaged to the scoring size, as chromaticity
  // (255 R / (R + G + B + 24), 255 G / (R + G + B + 24)): brightness (shading,
  // shadows) barely changes it. Throws hdtrack::Error when the size or type is wrong.
  // Call it after SetForeground, for the same frame: without a call since the last
  // SetForeground (or with colour_weight 0) costs are the silhouette mismatch alone.
  void SetColour(const cv::Mat& frame);
  double ColourWeight() const;
  // costs[i] = number of scoring-resolution pixels where candidate i's silhouette and
  // the foreground differ, uncertain pixels left out (plus the colour-layout term), whatever the workers and tiles. Candidates are spread over
  // the workers; no allocation per call. costs.size() must equal candidates.size().
  // Throws hdtrack::Error when a worker process ended or hung (the scorer is then unusable).
  void Score(std::span<const Pose> candidates, std::span<double> costs) override;

  // The person's shape (core/tracking/pose_scorer.h): widths for every later Score (the
  // shape given at construction keeps its ratios; its widths are replaced), and the
  // observations the shape estimate weighs again: KeepObservation copies the current
  // scoring-resolution foreground into `slot` (allocating only the first time a slot is
  // used), ScoreKept scores on a kept one with per-candidate widths, silhouettes only,
  // whatever the workers (the same costs with threads or processes, any count).
  bool ScoresShape() const override { return true; }
  void SetWidthScales(const WidthScales& widths) override;
  void KeepObservation(int slot) override;
  void ScoreKept(int slot, std::span<const Pose> candidates, std::span<const WidthScales> widths,
                 std::span<double> costs) override;

  const cv::Mat& ScoringForeground() const;  // CV_8U 0/255 (kUncertainForeground where uncertain), width x height
  int Width() const;
  int Height() const;
  int Threads() const;        // workers (threads or processes)
  bool UsesProcesses() const;
  // CPU time the workers (threads or processes) have used so far, in seconds: with
  // wall time it tells whether they ran side by side or shared one core.
  double WorkerCpuSeconds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hdtrack::render

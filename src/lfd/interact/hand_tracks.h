#pragma once
// Hands tracked across Leap frames for the gestures (thesis 5.3), with the device's anomalies
// (thesis 8.2) filtered out: a hand of low confidence or outside the sensor's reliable range
// is not seen; a palm that jumps further than a hand can move in one frame (a far-off false
// position) is dropped for that frame; a hand missing for a short dropout keeps its track (its
// last pose, not moving) so a two-hand gesture stays a two-hand gesture, and so does a frozen
// hand (the device repeating a pose to the bit: a real hand always trembles); a track unseen for
// `lost_s` ends. Poses are mapped into display axes through the calibration's affine, so every
// gesture works in display millimetres and the display's axes.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "lfd/interact/leap_calibration.h"
#include "lfd/interact/leap_frame.h"

namespace lfd {

struct HandTrackOptions {
  double min_confidence = 0.1;     // hands the device is less sure of are not seen
  // The sensor's reliable range, Leap mm (its field of view above the device): a hand outside
  // has left it (thesis 5.3.1: the object is then bound to the display's extents).
  Eigen::Vector3d range_min = Eigen::Vector3d(-250, 60, -200);
  Eigen::Vector3d range_max = Eigen::Vector3d(250, 550, 200);
  double max_speed_mm_s = 3000.0;  // a palm faster than this between frames is a false position
  double jump_slack_mm = 20.0;     // … beyond this slack (tremor, timestamp jitter)
  double lost_s = 0.25;            // a track unseen this long ends (longer than the device's dropouts)
  // Leap → display; only the linear part matters to gestures (they act on motion). Default:
  // the device's axes parallel to the display's (thesis 5.2), millimetre for millimetre.
  Affine34 display_from_leap = (Affine34() << 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0).finished();
  void Check() const;
};

// One tracked hand at the current frame, in display axes and mm.
struct HandTrack {
  int64_t id = 0;
  bool left = false;
  Eigen::Vector3d palm = Eigen::Vector3d::Zero();     // display mm (the last accepted when not seen)
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // display from hand
  double grab = 0.0;
  bool seen = false;   // accepted in this frame
  bool moved = false;  // seen in this frame and before: the deltas below are valid
  Eigen::Vector3d palm_delta = Eigen::Vector3d::Zero();           // since it was last seen
  Eigen::Quaterniond rotation_delta = Eigen::Quaterniond::Identity();  // display axes, since it was last seen
  double last_seen_s = 0.0;
  double first_seen_s = 0.0;
  Eigen::Vector3d leap_palm = Eigen::Vector3d::Zero(), leap_direction = Eigen::Vector3d::Zero();  // as the device said
};

// How much farther apart two hands are than at their previous sighting (both must have
// moved): the two-hand scale and zoom gestures' factor; nullopt when they were closer than 1 mm.
std::optional<double> PalmDistanceRatio(const HandTrack& a, const HandTrack& b);

class HandTracker {
 public:
  explicit HandTracker(const HandTrackOptions& options = {});
  // Takes the next frame (timestamps must not go back; a frame from before the previous is
  // ignored and counted). Returns the live tracks, at most two: the longest-tracked first,
  // then left to right as seen in display x.
  const std::vector<HandTrack>& Update(const LeapFrame& frame);
  const std::vector<HandTrack>& tracks() const { return live_; }
  double time_s() const { return t_; }
  // What the filter dropped so far.
  int64_t rejected_jumps() const { return rejected_jumps_; }
  int64_t rejected_out_of_range() const { return rejected_range_; }
  int64_t rejected_confidence() const { return rejected_confidence_; }
  int64_t frozen() const { return frozen_; }  // hands repeated to the bit from the frame before
  int64_t out_of_order_frames() const { return out_of_order_; }
  const HandTrackOptions& options() const { return options_; }

 private:
  HandTrackOptions options_;
  Eigen::Matrix3d linear_, rotation_;  // display_from_leap's linear part and its nearest rotation
  std::vector<HandTrack> all_, live_;
  double t_ = 0.0;
  bool started_ = false;
  int64_t rejected_jumps_ = 0, rejected_range_ = 0, rejected_confidence_ = 0, frozen_ = 0, out_of_order_ = 0;
};

}  // namespace lfd

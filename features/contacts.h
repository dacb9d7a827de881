// Foot contact labels (DESIGN.md section 3) for the four contact joints in the order left heel,
// left toe, right heel, right toe: speed below a threshold (m/s) and height above the ground
// below a threshold (m), with hysteresis and minimum contact and gap durations (s). Every
// threshold is physical, so the same motion at any frame rate gets the same contacts in
// seconds. Canonical space: Y up, metres. Kernels on caller-owned memory; thread-safe.
//
// "Height above the ground" is measured from where the joint rests when planted: an ankle
// joint sits several centimetres above the floor even when the heel is down, so each joint's
// planted clearance (a low percentile of its clearance over the frames where it is slow) is
// subtracted from its clearance above the ground. A still foot held in the air is therefore
// never a contact, whatever the joint's offset from the sole.
#pragma once

#include <array>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "formats/config.h"

namespace mocapforge::features {

inline constexpr int kContactJoints = 4;  // left heel, left toe, right heel, right toe

struct ContactThresholds {
  double velocity_mps = formats::LabelsConfig{}.contact_velocity_mps;  // in contact below this speed
  double height_m = formats::LabelsConfig{}.contact_height_m;  // ... and below this lift above the planted clearance
};

// Defaults measured on ../shared/corpus (docs/labels.md, scripts/measure_contacts.py): the
// heel joint sits at the ankle and swings about the heel while the heel is down (95th
// percentile of stance speeds 0.61-0.72 m/s walking, 0.79-0.96 m/s running; a running stance's
// slowest heel frame up to 0.37 m/s); the toe joint rolls about the toe tip at push-off
// (0.60-0.68 m/s walking). The height test keeps a slow foot in the air out. The values are
// defined once, in formats::LabelsConfig (the config's [labels]); these take theirs from it.
struct ContactOptions {
  ContactThresholds heel{formats::LabelsConfig{}.contact_velocity_mps, formats::LabelsConfig{}.contact_height_m};
  ContactThresholds toe{formats::LabelsConfig{}.toe_velocity_mps(), formats::LabelsConfig{}.toe_height_m()};
  // A contact continues while speed and lift stay below threshold * hysteresis (>= 1).
  double hysteresis = formats::LabelsConfig{}.hysteresis;
  double min_contact_s = formats::LabelsConfig{}.min_contact_s;  // shorter contacts are dropped
  double min_gap_s = formats::LabelsConfig{}.min_gap_s;          // shorter gaps between contacts are filled
  // The planted clearance is this percentile of a joint's clearance over its slow frames.
  double planted_percentile = 0.05;
};

struct ContactDiagnostics {
  std::array<double, kContactJoints> planted_clearance_m{};  // per joint
  std::array<double, kContactJoints> duty_factor{};          // share of frames in contact
  // Frames that are slow enough but too high: what a velocity-only rule would add.
  std::array<int, kContactJoints> slow_but_lifted_frames{};
};

// Speed of each joint per frame in m/s by central differences (one-sided at the ends).
// positions: [frames * kContactJoints], frame-major. speed: same size.
void JointSpeeds(std::span<const Eigen::Vector3d> positions, int frames, double fps,
                 std::vector<double>* speed);

// Contacts per frame, 1 or 0, [frames * kContactJoints]. `ground_y` gives the ground height
// under each joint per frame (same layout), or is empty for a flat floor at y = 0 (the
// planted clearance then absorbs the floor's height).
void DetectContacts(std::span<const Eigen::Vector3d> positions, std::span<const double> ground_y,
                    int frames, double fps, const ContactOptions& options,
                    std::vector<float>* contacts, ContactDiagnostics* diagnostics = nullptr);

// Fills gaps shorter than min_gap frames, then drops runs shorter than min_run frames, in one
// 0/1 column (stride = distance between consecutive frames' values).
void CleanRuns(float* column, int frames, int stride, int min_run, int min_gap);

// Frames for a duration at a frame rate: round(seconds * fps), at least 0.
int FramesFor(double seconds, double fps);

}  // namespace mocapforge::features

#pragma once
/// @file ceres_quiet.hpp
/// Ceres logs through glog to stderr (for example "covariance matrix is near rank deficient",
/// which the fits report themselves as an uncertainty of n/a). The calibrate commands keep
/// stderr for their own progress and messages, so glog is turned down to fatal errors once.
/// Private to the calibrate library.

#include <glog/logging.h>

namespace robosched::calibrate {

inline void QuietCeres() {
  static const bool done = [] {
    FLAGS_minloglevel = google::GLOG_FATAL;
    FLAGS_stderrthreshold = google::GLOG_FATAL;
    return true;
  }();
  (void)done;
}

}  // namespace robosched::calibrate

#pragma once
/// PCD files from any tool (PCL, Open3D, ROS pcl_ros) read with PCL's own PCDReader: DATA
/// ascii, binary and binary_compressed, every field type PCL knows, as float columns. The only
/// file of apps/ that includes PCL.
#include <filesystem>

#include "common/pcd.hpp"

namespace mineloop::app {

/// The cloud in `path` as float columns, one per field, in the file's field order; a field with
/// COUNT n > 1 gives the columns name_0 ... name_(n-1); padding fields ("_") are skipped.
/// Integer and double values are converted to float; an organized cloud (HEIGHT > 1) is read
/// row by row; NaN points are kept. Throws InputError "<path>: <what is wrong>" when the file
/// is missing, truncated or corrupt. PCL's console output is capped at errors during the read
/// (so its warnings do not appear without a file name), and any error PCL prints is followed
/// by the InputError naming the file. Not to be called while other threads use PCL's console.
CloudColumns readPcdFile(const std::filesystem::path& path);

}  // namespace mineloop::app

# OpenCV's core, imgproc and video modules (DIS optical flow), as Debian's libopencv-video-dev
# installs them. Debian ships OpenCV's own CMake package only in libopencv-dev, which pulls in
# every module (74 packages); this finds the three libraries adf links and defines the
# imported target adf::opencv_video.
find_path(OpenCVVideo_INCLUDE_DIR opencv2/video/tracking.hpp PATH_SUFFIXES opencv4)
find_library(OpenCVVideo_video_LIBRARY opencv_video)
find_library(OpenCVVideo_imgproc_LIBRARY opencv_imgproc)
find_library(OpenCVVideo_core_LIBRARY opencv_core)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCVVideo
  REQUIRED_VARS OpenCVVideo_INCLUDE_DIR OpenCVVideo_video_LIBRARY OpenCVVideo_imgproc_LIBRARY OpenCVVideo_core_LIBRARY
  REASON_FAILURE_MESSAGE "install the Debian package libopencv-video-dev (tools/install-deps)")
if(OpenCVVideo_FOUND AND NOT TARGET adf::opencv_video)
  add_library(adf::opencv_video INTERFACE IMPORTED)
  set_target_properties(adf::opencv_video PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${OpenCVVideo_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${OpenCVVideo_video_LIBRARY};${OpenCVVideo_imgproc_LIBRARY};${OpenCVVideo_core_LIBRARY}")
endif()

# The OpenCV 4 modules HSC Trainer uses, from Debian's per-module packages
# (libopencv-{core,imgproc,imgcodecs,videoio,highgui}-dev in debian-packages.txt). Those install
# each module's headers and library but not OpenCVConfig.cmake, which only the libopencv-dev
# metapackage ships: it depends on every module (contrib, dnn, viz, ...) and pulls VTK,
# Tesseract and MPI with them, 50 more packages (61 MB to download) that nothing here uses.
#
#   hsc_find_opencv(<module>...)   defines the imported target hsc::opencv_<module> for each
#                                  (its headers as system headers).

include_guard(GLOBAL)

find_path(HSC_OPENCV_INCLUDE_DIR opencv2/core/version.hpp PATH_SUFFIXES opencv4
          DOC "OpenCV 4's include directory (libopencv-core-dev)")
if(NOT HSC_OPENCV_INCLUDE_DIR)
  message(FATAL_ERROR "OpenCV 4 headers (opencv2/core/version.hpp) not found: expected "
                      "Debian's libopencv-core-dev (make deps installs debian-packages.txt)")
endif()
file(STRINGS ${HSC_OPENCV_INCLUDE_DIR}/opencv2/core/version.hpp hsc_opencv_major
     REGEX "^#define CV_VERSION_MAJOR +[0-9]+")
string(REGEX REPLACE ".* ([0-9]+)$" "\\1" hsc_opencv_major "${hsc_opencv_major}")
if(NOT hsc_opencv_major EQUAL 4)
  message(FATAL_ERROR "OpenCV in ${HSC_OPENCV_INCLUDE_DIR} is version ${hsc_opencv_major}: "
                      "expected 4 (Debian 12's libopencv-*-dev)")
endif()

function(hsc_find_opencv)
  foreach(module IN LISTS ARGN)
    if(TARGET hsc::opencv_${module})
      continue()
    endif()
    if(NOT EXISTS ${HSC_OPENCV_INCLUDE_DIR}/opencv2/${module}.hpp)
      message(FATAL_ERROR "OpenCV module '${module}' headers not found in "
                          "${HSC_OPENCV_INCLUDE_DIR}: expected Debian's libopencv-${module}-dev")
    endif()
    find_library(HSC_OPENCV_${module}_LIBRARY opencv_${module}
                 DOC "OpenCV's ${module} module (libopencv-${module}-dev)")
    if(NOT HSC_OPENCV_${module}_LIBRARY)
      message(FATAL_ERROR "OpenCV module library opencv_${module} not found: expected Debian's "
                          "libopencv-${module}-dev")
    endif()
    add_library(hsc::opencv_${module} UNKNOWN IMPORTED GLOBAL)
    set_target_properties(hsc::opencv_${module} PROPERTIES
      IMPORTED_LOCATION ${HSC_OPENCV_${module}_LIBRARY}
      INTERFACE_INCLUDE_DIRECTORIES ${HSC_OPENCV_INCLUDE_DIR})
  endforeach()
endfunction()

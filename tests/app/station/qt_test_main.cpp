// The main of the station's test programs: GoogleTest inside a QApplication. The programs
// built with HSC_QT_OFFSCREEN draw on Qt's offscreen platform (no display needed); the others
// run under xvfb-run (their screenshots and the X pointer need a real X server). Where
// HSC_DEVICE_BIN is defined, sessions that spawn their own device (--spawn-device) spawn this
// build's nact3d-device.
#include <gtest/gtest.h>

#include <QApplication>
#include <QtGlobal>
#include <cstdlib>

int main(int argc, char** argv) {
#ifdef HSC_QT_OFFSCREEN
  qputenv("QT_QPA_PLATFORM", "offscreen");
#endif
#ifdef HSC_DEVICE_BIN
  setenv("HSC_DEVICE_BIN", HSC_DEVICE_BIN, 1);
#endif
  QApplication application(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

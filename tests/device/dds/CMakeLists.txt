# Tests of device/dds (label device).
hsc_add_gtest(NAME hsc_device_dds_tests LABEL device USES_FAST_DDS
  SOURCES
    idl_conversions_test.cpp
    participant_factory_test.cpp
  LIBS hsc_device_dds hsc_device_idl hsc_test_support_dds fastrtps)

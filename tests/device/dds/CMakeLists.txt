# Tests of device/dds (label device).

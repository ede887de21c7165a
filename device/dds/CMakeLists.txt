# device/dds: the IDL and its generated types, the DDS participant factory, the nact3d-device
# executable and the app-side DDS device link. Fast DDS stays PRIVATE to these targets.

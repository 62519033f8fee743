// Anchor for the shared LibTorch precompiled header (see plugin/CMakeLists.txt).

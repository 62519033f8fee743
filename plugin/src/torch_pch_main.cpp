// Anchor for the executables' LibTorch precompiled header (see plugin/CMakeLists.txt).
int main() { return 0; }

#include <cstdio>
int main() { std::puts("navspace: under construction"); return 0; }

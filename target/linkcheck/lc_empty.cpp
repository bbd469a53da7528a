// SPDX-License-Identifier: MIT
// sora link check — the baseline image: vector table, startup, semihosting
// exit and nothing of the core. Sizes of the other images are reported
// relative to this one.
int main() {
  return 0;
}

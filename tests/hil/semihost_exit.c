/* exit-vm for the arm64 HIL VM: ends qemu-system-aarch64 with the given exit status through
 * semihosting SYS_EXIT (qemu runs with -semihosting-config enable=on,target=native,userspace=on).
 * Static, no libc: aarch64-linux-gnu-gcc -static -nostdlib -ffreestanding -O2. */
typedef unsigned long u64;

static u64 semihost(u64 op, const void* arg) {
  register u64 x0 __asm__("x0") = op;
  register const void* x1 __asm__("x1") = arg;
  __asm__ volatile("hlt #0xf000" : "+r"(x0) : "r"(x1) : "memory");
  return x0;
}

void entry(u64* sp) __attribute__((used, noreturn));
void entry(u64* sp) {
  const u64 argc = sp[0];
  const char* const* argv = (const char* const*)(sp + 1);
  u64 code = 1;
  if (argc > 1) {
    code = 0;
    for (const char* p = argv[1]; *p >= '0' && *p <= '9'; ++p) code = code * 10 + (u64)(*p - '0');
  }
  /* AArch64 SYS_EXIT (0x18) takes a block {reason, subcode}; 0x20026 = ADP_Stopped_ApplicationExit. */
  const u64 block[2] = {0x20026, code};
  semihost(0x18, block);
  for (;;) {
  }
}

__asm__(".global _start\n_start:\n  mov x0, sp\n  bl entry\n");

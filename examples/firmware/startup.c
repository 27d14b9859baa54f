/* startup.c: minimal Cortex-M startup for running under QEMU with semihosting.
 *
 * Generic: holds no application code.  Provides the vector table and
 * Reset_Handler, then hands over to newlib's rdimon-crt0 (_start), which
 * zeroes .bss, sets up heap, stack and stdio through semihosting, calls
 * main() and exits with its return value.  Link with --specs=rdimon.specs
 * and link.ld.  Works for Cortex-M4F (hard float) and Cortex-M0 (soft float).
 */
#include <stdint.h>

/* Symbols from link.ld. */
extern uint32_t __stack_top[], __data_load[], __data_start[], __data_end[];

extern void _start(void); /* newlib rdimon-crt0 */
void Reset_Handler(void);

/* Any fault or unexpected interrupt: semihosting SYS_EXIT_EXTENDED
 * (op 0x20) with reason ADP_Stopped_ApplicationExit (0x20026) and exit
 * code 134, so a crash ends QEMU at once instead of hanging. */
static void Fault_Handler(void)
{
    static const unsigned long blk[2] = { 0x20026ul, 134ul };
    register unsigned long r0 __asm__("r0") = 0x20ul;
    register const unsigned long *r1 __asm__("r1") = blk;
    __asm__ volatile ("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    for (;;) {
    }
}

/* The table holds uintptr_t, not function pointers: ISO C (-Wpedantic)
 * forbids casting the object address __stack_top to a function pointer. */
#define V(f) ((uintptr_t)(f))

/* Vector table, placed at address 0 by link.ld (KEEP there, `used` here,
 * so --gc-sections cannot drop it). */
__attribute__((section(".isr_vector"), used))
const uintptr_t vectors[16] = {
    V(__stack_top),    /*  0: initial SP */
    V(Reset_Handler),  /*  1: Reset */
    V(Fault_Handler),  /*  2: NMI */
    V(Fault_Handler),  /*  3: HardFault */
    V(Fault_Handler),  /*  4: MemManage */
    V(Fault_Handler),  /*  5: BusFault */
    V(Fault_Handler),  /*  6: UsageFault */
    0, 0, 0, 0,        /*  7-10: reserved */
    V(Fault_Handler),  /* 11: SVCall */
    V(Fault_Handler),  /* 12: DebugMonitor */
    0,                 /* 13: reserved */
    V(Fault_Handler),  /* 14: PendSV */
    V(Fault_Handler),  /* 15: SysTick */
};

void Reset_Handler(void)
{
#if defined(__ARM_FP)
    /* Enable the FPU (CPACR: CP10 and CP11 full access) before any FP
     * instruction runs, else the first one raises a UsageFault. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile ("dsb\n\tisb" ::: "memory");
#endif
    /* Copy initialised data from flash to RAM (rdimon-crt0 does not). */
    {
        const uint32_t *src = __data_load;
        uint32_t *dst = __data_start;
        while (dst < __data_end) {
            *dst++ = *src++;
        }
    }
    _start(); /* does not return */
    for (;;) {
    }
}

//! The CPU level a build was compiled for, checked before anything else runs.
//!
//! The default build targets the x86-64 baseline (SSE2) and runs on every x86_64 CPU. A build for
//! the x86-64-v3 level (`RUSTFLAGS="-C target-cpu=x86-64-v3"`, `scripts/cpu-build.sh`: AVX2,
//! BMI2, FMA and the rest, Intel Haswell of 2013 and AMD Excavator of 2015 onwards) runs
//! campaigns faster and gives bit for bit the same results (Rust never fuses a multiply and an
//! add by itself, and no computation of the crate depends on the level; `scripts/check-cpu-build.sh`
//! compares the two builds' results). Such a build would stop with an illegal instruction on a CPU
//! without those features, for example an older partition of a cluster.
//!
//! So on Linux such a build refuses that CPU before any of its own code runs: an entry in
//! `.init_array` (run by the C runtime before `main` and before the Rust runtime) calls a check
//! written in assembly, which no compiler setting can give an AVX instruction. It reads CPUID and
//! `XCR0` and, when a feature is missing, writes one `error:` line to stderr and exits with status 1
//! (`exit::ERROR`) through system calls. [`missing_v3`] is the same decision in Rust, with the
//! missing features' names, for tests and tools; the two are tested to agree.
/// The CPUID words that hold the x86-64-v3 feature bits (and the OS's saved register state).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CpuIdWords {
    /// Leaf 1, `ecx`.
    pub leaf1_ecx: u32,
    /// Leaf 7 sub-leaf 0, `ebx` (0 when the CPU has no leaf 7).
    pub leaf7_ebx: u32,
    /// Leaf `0x8000_0001`, `ecx` (0 when the CPU has no such leaf).
    pub ext1_ecx: u32,
    /// `XCR0`, the register state the OS saves (read only when the OS enabled `xgetbv`).
    pub xcr0: Option<u64>,
}

/// The features of x86-64-v3 and x86-64-v2 beyond the baseline: `(name, word, bit)`, word 0 =
/// leaf 1 `ecx`, 1 = leaf 7 `ebx`, 2 = leaf `0x8000_0001` `ecx` (Intel SDM vol. 2A, CPUID).
const FEATURES: [(&str, usize, u32); 16] = [
    ("SSE3", 0, 0),
    ("SSSE3", 0, 9),
    ("FMA", 0, 12),
    ("CMPXCHG16B", 0, 13),
    ("SSE4.1", 0, 19),
    ("SSE4.2", 0, 20),
    ("MOVBE", 0, 22),
    ("POPCNT", 0, 23),
    ("XSAVE", 0, 26),
    ("AVX", 0, 28),
    ("F16C", 0, 29),
    ("BMI1", 1, 3),
    ("AVX2", 1, 5),
    ("BMI2", 1, 8),
    ("LAHF-SAHF", 2, 0),
    ("LZCNT", 2, 5),
];

/// The x86-64-v3 features the CPU described by `id` lacks, in the order of the table above, then
/// `OS AVX state` when the OS does not save the AVX registers (`OSXSAVE` off, or `XCR0` without
/// its SSE and AVX bits). Empty: an x86-64-v3 build runs there.
pub fn missing_v3(id: &CpuIdWords) -> Vec<&'static str> {
    let words = [id.leaf1_ecx, id.leaf7_ebx, id.ext1_ecx];
    let mut missing: Vec<&'static str> =
        FEATURES.iter().filter(|(_, w, bit)| words[*w] & (1 << bit) == 0).map(|(name, _, _)| *name).collect();
    let osxsave = id.leaf1_ecx & (1 << 27) != 0;
    if !(osxsave && id.xcr0.is_some_and(|x| x & 0b110 == 0b110)) {
        missing.push("OS AVX state");
    }
    missing
}

/// This CPU's [`CpuIdWords`].
#[cfg(target_arch = "x86_64")]
pub fn this_cpu() -> CpuIdWords {
    use std::arch::x86_64::{__cpuid, __cpuid_count};
    // (CPUID is present on every x86_64 CPU; the unsafe blocks are for the Rust versions that
    // still declare it unsafe)
    #[allow(unused_unsafe)]
    let (max, max_ext) = unsafe { (__cpuid(0).eax, __cpuid(0x8000_0000).eax) };
    #[allow(unused_unsafe)]
    let leaf1_ecx = unsafe { __cpuid(1).ecx };
    #[allow(unused_unsafe)]
    let leaf7_ebx = if max >= 7 { unsafe { __cpuid_count(7, 0).ebx } } else { 0 };
    #[allow(unused_unsafe)]
    let ext1_ecx = if max_ext >= 0x8000_0001 { unsafe { __cpuid(0x8000_0001).ecx } } else { 0 };
    CpuIdWords { leaf1_ecx, leaf7_ebx, ext1_ecx, xcr0: xcr0(leaf1_ecx) }
}

/// `XCR0` when the CPU has XSAVE and the OS enabled `xgetbv` (`OSXSAVE`): bits 26 and 27 of
/// leaf 1 `ecx`.
#[cfg(target_arch = "x86_64")]
fn xcr0(leaf1_ecx: u32) -> Option<u64> {
    /// # Safety
    /// The CPU must have XSAVE and the OS must have enabled `xgetbv` (OSXSAVE).
    #[target_feature(enable = "xsave")]
    unsafe fn read() -> u64 {
        // SAFETY: the caller checked XSAVE and OSXSAVE
        unsafe { std::arch::x86_64::_xgetbv(0) }
    }
    let (xsave, osxsave) = (leaf1_ecx & (1 << 26) != 0, leaf1_ecx & (1 << 27) != 0);
    // SAFETY: both checked just now
    (xsave && osxsave).then(|| unsafe { read() })
}

/// Bits of leaf 1 `ecx`, leaf 7 `ebx` and leaf `0x8000_0001` `ecx` an x86-64-v3 CPU has (the
/// table above, with OSXSAVE, bit 27 of leaf 1 `ecx`).
const fn masks() -> [u32; 3] {
    let mut m = [1 << 27, 0, 0];
    let mut i = 0;
    while i < FEATURES.len() {
        m[FEATURES[i].1] |= 1 << FEATURES[i].2;
        i += 1;
    }
    m
}
const MASKS: [u32; 3] = masks();

// The check in assembly (System V ABI, AT&T syntax):
// - `hauv_cpu_v3_words_ok(leaf1_ecx, leaf7_ebx, ext1_ecx, xcr0_low) -> u32`: 1 when every mask's
//   bits are set and XCR0 has its SSE and AVX bits (1 and 2), else 0;
// - `hauv_cpu_v3_entry()`: reads CPUID (leaves 7 and 0x8000_0001 only when the CPU has them) and
//   XCR0 (only with XSAVE and OSXSAVE, bits 26 and 27 of leaf 1 `ecx`), returns when the words
//   are ok, else (Linux) writes the message with `write(2, ...)` and ends with `exit_group(1)`.
#[cfg(all(target_arch = "x86_64", target_os = "linux"))]
std::arch::global_asm!(
    ".pushsection .text.hauv_cpu_v3,\"ax\",@progbits",
    ".globl hauv_cpu_v3_words_ok",
    ".p2align 4",
    "hauv_cpu_v3_words_ok:",
    "    andl ${m1}, %edi",
    "    cmpl ${m1}, %edi",
    "    jne 1f",
    "    andl ${m7}, %esi",
    "    cmpl ${m7}, %esi",
    "    jne 1f",
    "    andl ${me}, %edx",
    "    cmpl ${me}, %edx",
    "    jne 1f",
    "    andl $6, %ecx",
    "    cmpl $6, %ecx",
    "    jne 1f",
    "    movl $1, %eax",
    "    ret",
    "1:",
    "    xorl %eax, %eax",
    "    ret",
    ".globl hauv_cpu_v3_entry",
    ".p2align 4",
    "hauv_cpu_v3_entry:",
    "    pushq %rbx",
    "    pushq %r12",
    "    pushq %r13",
    "    pushq %r14",
    "    xorl %r12d, %r12d",
    "    xorl %r13d, %r13d",
    "    xorl %r14d, %r14d",
    "    xorl %eax, %eax",
    "    xorl %ecx, %ecx",
    "    cpuid",
    "    cmpl $7, %eax",
    "    jb 2f",
    "    movl $7, %eax",
    "    xorl %ecx, %ecx",
    "    cpuid",
    "    movl %ebx, %r12d",
    "2:",
    "    movl $0x80000000, %eax",
    "    xorl %ecx, %ecx",
    "    cpuid",
    "    cmpl $0x80000001, %eax",
    "    jb 3f",
    "    movl $0x80000001, %eax",
    "    xorl %ecx, %ecx",
    "    cpuid",
    "    movl %ecx, %r13d",
    "3:",
    "    movl $1, %eax",
    "    xorl %ecx, %ecx",
    "    cpuid",
    "    movl %ecx, %r8d",
    "    movl %ecx, %eax",
    "    andl $0x0C000000, %eax",
    "    cmpl $0x0C000000, %eax",
    "    jne 4f",
    "    xorl %ecx, %ecx",
    "    xgetbv",
    "    movl %eax, %r14d",
    "4:",
    "    movl %r8d, %edi",
    "    movl %r12d, %esi",
    "    movl %r13d, %edx",
    "    movl %r14d, %ecx",
    "    call hauv_cpu_v3_words_ok",
    // (a label for scripts/check-cpu-build.sh, which forces the answer here under gdb)
    ".globl hauv_cpu_v3_decided",
    "hauv_cpu_v3_decided:",
    "    testl %eax, %eax",
    "    jz 5f",
    "    popq %r14",
    "    popq %r13",
    "    popq %r12",
    "    popq %rbx",
    "    ret",
    "5:",
    "    movl $1, %eax",
    "    movl $2, %edi",
    "    leaq hauv_cpu_v3_message(%rip), %rsi",
    "    movl $(hauv_cpu_v3_message_end - hauv_cpu_v3_message), %edx",
    "    syscall",
    "    movl $231, %eax",
    "    movl ${error}, %edi",
    "    syscall",
    "    ud2",
    ".popsection",
    ".pushsection .rodata.hauv_cpu_v3,\"a\",@progbits",
    "hauv_cpu_v3_message:",
    ".ascii \"error: this hauv was built for x86-64-v3 CPUs (RUSTFLAGS=-C target-cpu=x86-64-v3: AVX, AVX2, \"",
    ".ascii \"BMI1, BMI2, FMA, F16C, LZCNT, MOVBE and the x86-64-v2 set) and this CPU lacks one of them; \"",
    ".ascii \"build it for any x86_64 CPU with cargo build --release (no RUSTFLAGS)\\n\"",
    "hauv_cpu_v3_message_end:",
    ".popsection",
    m1 = const MASKS[0],
    m7 = const MASKS[1],
    me = const MASKS[2],
    error = const super::exit::ERROR,
    options(att_syntax)
);

#[cfg(all(target_arch = "x86_64", target_os = "linux"))]
unsafe extern "C" {
    fn hauv_cpu_v3_words_ok(leaf1_ecx: u32, leaf7_ebx: u32, ext1_ecx: u32, xcr0_low: u32) -> u32;
    // (a baseline build calls it only from the tests)
    #[cfg_attr(not(target_feature = "avx2"), allow(dead_code))]
    fn hauv_cpu_v3_entry();
}

/// The assembly check's decision for `id` (what the entry before `main` decides for this CPU).
#[cfg(all(target_arch = "x86_64", target_os = "linux"))]
pub fn v3_words_ok(id: &CpuIdWords) -> bool {
    // (XCR0 as the entry reads it: 0 when the OS did not enable XGETBV)
    let xcr0 = id.xcr0.unwrap_or(0) as u32;
    // SAFETY: a leaf function of the global assembly above that reads only its four arguments
    unsafe { hauv_cpu_v3_words_ok(id.leaf1_ecx, id.leaf7_ebx, id.ext1_ecx, xcr0) == 1 }
}

/// The entry the C runtime calls before `main` in a Linux build for x86-64-v3.
#[cfg(all(target_arch = "x86_64", target_os = "linux", target_feature = "avx2"))]
#[used]
#[unsafe(link_section = ".init_array")]
static CPU_CHECK_BEFORE_MAIN: unsafe extern "C" fn() = hauv_cpu_v3_entry;

/// In a build for x86-64-v3 (`target_feature = "avx2"`), exit with status 1 and one `error:` line
/// when this CPU lacks one of its features; nothing in other builds. On Linux the same check has
/// already run before `main` (this call also makes the linker keep it). On other systems this
/// is the check, in Rust, as early as `main` can make it (compiled for x86-64-v3 itself, it may
/// not get as far as its message on a CPU without AVX).
pub fn check() {
    #[cfg(all(target_arch = "x86_64", target_os = "linux", target_feature = "avx2"))]
    {
        // SAFETY: the assembly entry preserves the callee-saved registers it uses and either
        // returns or ends the process
        unsafe { hauv_cpu_v3_entry() };
    }
    #[cfg(all(target_arch = "x86_64", not(target_os = "linux"), target_feature = "avx2"))]
    {
        let missing = missing_v3(&this_cpu());
        if !missing.is_empty() {
            eprintln!(
                "error: this hauv was built for x86-64-v3 CPUs (RUSTFLAGS=\"-C target-cpu=x86-64-v3\") and this CPU \
                 lacks {}: build it for any x86_64 CPU with `cargo build --release` (no RUSTFLAGS)",
                missing.join(", ")
            );
            std::process::exit(super::exit::ERROR);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A CPU with every v3 feature and an OS that saves the AVX state.
    fn full() -> CpuIdWords {
        let word = |w: usize| FEATURES.iter().filter(|f| f.1 == w).fold(0u32, |acc, f| acc | (1 << f.2));
        CpuIdWords { leaf1_ecx: word(0) | (1 << 27), leaf7_ebx: word(1), ext1_ecx: word(2), xcr0: Some(0b111) }
    }

    /// The assembly decision agrees with the Rust one (every test case below goes through both).
    fn agree(id: &CpuIdWords) {
        #[cfg(all(target_arch = "x86_64", target_os = "linux"))]
        assert_eq!(v3_words_ok(id), missing_v3(id).is_empty(), "{id:?}");
    }

    #[test]
    fn a_v3_cpu_lacks_nothing_and_each_missing_bit_is_named() {
        assert!(missing_v3(&full()).is_empty());
        agree(&full());
        for (name, w, bit) in FEATURES {
            let mut id = full();
            match w {
                0 => id.leaf1_ecx &= !(1 << bit),
                1 => id.leaf7_ebx &= !(1 << bit),
                _ => id.ext1_ecx &= !(1 << bit),
            }
            assert_eq!(missing_v3(&id), vec![name], "{name}");
            agree(&id);
        }
    }

    #[test]
    fn avx_needs_the_os_to_save_its_registers() {
        // a Sandy Bridge-like CPU without leaf 7's features, and an OS without AVX state
        let mut id = full();
        id.leaf7_ebx = 0;
        assert_eq!(missing_v3(&id), vec!["BMI1", "AVX2", "BMI2"]);
        for (osxsave, xcr0) in [(false, Some(0b111)), (true, None), (true, Some(0b011)), (true, Some(0b101))] {
            let mut id = full();
            if !osxsave {
                id.leaf1_ecx &= !(1 << 27);
            }
            id.xcr0 = xcr0;
            assert_eq!(missing_v3(&id), vec!["OS AVX state"], "OSXSAVE {osxsave}, XCR0 {xcr0:?}");
            agree(&id);
        }
        // a baseline-only CPU (SSE2 and nothing above it) lacks all of them
        let none = CpuIdWords { leaf1_ecx: 0, leaf7_ebx: 0, ext1_ecx: 0, xcr0: None };
        assert_eq!(missing_v3(&none).len(), FEATURES.len() + 1);
        agree(&none);
        // bits outside the masks change nothing
        let noisy = CpuIdWords { leaf1_ecx: !0, leaf7_ebx: !0, ext1_ecx: !0, xcr0: Some(!0) };
        assert!(missing_v3(&noisy).is_empty());
        agree(&noisy);
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn this_cpu_reads_the_bits_std_detects() {
        // std's own detection of the same features (independent of the table's bit numbers)
        let id = this_cpu();
        let missing = missing_v3(&id);
        for (name, has) in [
            ("AVX2", std::arch::is_x86_feature_detected!("avx2")),
            ("BMI2", std::arch::is_x86_feature_detected!("bmi2")),
            ("FMA", std::arch::is_x86_feature_detected!("fma")),
            ("MOVBE", std::arch::is_x86_feature_detected!("movbe")),
            ("LZCNT", std::arch::is_x86_feature_detected!("lzcnt")),
            ("SSE4.2", std::arch::is_x86_feature_detected!("sse4.2")),
            ("F16C", std::arch::is_x86_feature_detected!("f16c")),
            // std detects AVX only when the OS saves its registers too
            ("OS AVX state", std::arch::is_x86_feature_detected!("avx")),
        ] {
            assert_eq!(!missing.contains(&name), has, "{name}: CPUID words {id:?}");
        }
        agree(&id);
        // and the entry, which reads them itself, returns here on this CPU when it has the level
        // (on one without, it would end this test process with status 1)
        #[cfg(target_os = "linux")]
        if missing.is_empty() {
            // SAFETY: as in `check`
            unsafe { hauv_cpu_v3_entry() };
        }
    }
}

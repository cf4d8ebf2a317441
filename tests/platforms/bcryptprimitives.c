/* Test-only stand-in for bcryptprimitives.dll, which Debian's Wine 8 lacks: Rust's std
 * imports ProcessPrng from it for its random seed (HashMap keys). It goes next to the
 * test host, never into the .fmu; real Windows (8.1 and later) has the DLL.
 * ProcessPrng is filled from RtlGenRandom (advapi32's SystemFunction036). */
#include <windows.h>

BOOLEAN NTAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) {
    while (len > 0) {
        ULONG n = len > 0x40000000 ? 0x40000000 : (ULONG)len;
        if (!SystemFunction036(data, n)) return FALSE;
        data += n;
        len -= n;
    }
    return TRUE;
}

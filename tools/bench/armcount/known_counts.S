// A guest with known counts for the plugin's ctest (armcount.plugin_counts_exactly):
// between its two marks run exactly 12 instructions (the marker's ret, 10 dot-product
// instructions, the second bl), of which 4 SDOT (vector and by element, both widths)
// and 1 SMMLA; UDOT, UMMLA, USMMLA and USDOT count in neither class.
  .text
  .global sqhoi_armcount_mark
  .type sqhoi_armcount_mark, %function
sqhoi_armcount_mark:
  ret
  .size sqhoi_armcount_mark, . - sqhoi_armcount_mark

  .global main
  .type main, %function
main:
  stp x29, x30, [sp, #-16]!
  bl sqhoi_armcount_mark
  sdot v0.4s, v1.16b, v2.16b
  sdot v0.2s, v1.8b, v2.8b
  sdot v0.4s, v1.16b, v2.4b[3]
  sdot v3.2s, v4.8b, v31.4b[0]
  udot v0.4s, v1.16b, v2.16b
  udot v0.4s, v1.16b, v2.4b[1]
  smmla v0.4s, v1.16b, v2.16b
  ummla v0.4s, v1.16b, v2.16b
  usmmla v0.4s, v1.16b, v2.16b
  usdot v0.4s, v1.16b, v2.16b
  bl sqhoi_armcount_mark
  mov w0, #0
  ldp x29, x30, [sp], #16
  ret
  .size main, . - main
  .section .note.GNU-stack,"",%progbits

/* The committed test clip (clip/clip.rgb, see clip_info.hpp) as read-only data:
 * section .rodata.sqhoi_frames (the M55 linker script puts it in DDR). */
  .section .rodata.sqhoi_frames,"a"
  .balign 64
  .globl sqhoi_consumer_clip
  .type sqhoi_consumer_clip, %object
sqhoi_consumer_clip:
  .incbin "clip.rgb"
  .size sqhoi_consumer_clip, . - sqhoi_consumer_clip
  .section .note.GNU-stack,"",%progbits

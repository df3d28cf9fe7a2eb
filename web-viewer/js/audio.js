// The count-in's click: a short sine blip, scheduled on the audio clock (exact whatever the
// page's frame rate). One AudioContext for the page, made on the first user gesture.
let shared = null;

/** The page's AudioContext (resumed), or null where there is no audio. */
export function audioContext() {
  try {
    shared ||= new AudioContext();
    if (shared.state === 'suspended') shared.resume();
    return shared;
  } catch {
    return null;
  }
}

/** A click at audio time `when` (seconds, ctx.currentTime's clock); the accent is higher; `level`
 * its peak gain. Returns its oscillator (stop() it to cancel). */
export function click(ctx, accent, when = ctx.currentTime, level = 0.3) {
  const o = ctx.createOscillator();
  const g = ctx.createGain();
  o.frequency.value = accent ? 1320 : 880;
  g.gain.setValueAtTime(0.0001, when);
  g.gain.exponentialRampToValueAtTime(level, when + 0.005);
  g.gain.exponentialRampToValueAtTime(0.0001, when + 0.09);
  o.connect(g).connect(ctx.destination);
  o.start(when);
  o.stop(when + 0.1);
  return o;
}

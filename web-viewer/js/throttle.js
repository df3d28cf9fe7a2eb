// A value sent while a control is dragged: at most one send per `ms` (the server rate-limits
// control messages), the latest value always sent last, and at once when the drag ends.
export function throttled(send, ms = 150, { setTimer = setTimeout, clearTimer = clearTimeout } = {}) {
  let timer = 0;
  let latest;
  return {
    /** A value while dragging. */
    input(v) {
      latest = v;
      if (!timer) {
        timer = setTimer(() => {
          timer = 0;
          send(latest);
        }, ms);
      }
    },
    /** The value on release: sent now, a pending send dropped. */
    commit(v) {
      clearTimer(timer);
      timer = 0;
      latest = v;
      send(v);
    },
    get pending() {
      return !!timer;
    },
  };
}

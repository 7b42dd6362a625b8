// Placeholder script of `relief view` (the real page comes from the view-page branch): polls
// /api/status and shows /api/frame.png whenever the frame number changes.
"use strict";
let shown = -1;
async function poll() {
  try {
    const status = await (await fetch("/api/status")).json();
    document.getElementById("status").textContent = JSON.stringify(status, null, 2);
    if (status.frame !== shown && status.frame > 0) {
      shown = status.frame;
      document.getElementById("frame").src = "/api/frame.png?frame=" + status.frame;
    }
  } catch (e) {
    document.getElementById("status").textContent = String(e);
  }
  setTimeout(poll, 250);
}
poll();

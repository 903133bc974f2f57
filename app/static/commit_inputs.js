// DecARt explorer: a number box applies its typed value once, on Enter, Tab or when it loses focus (a click elsewhere).
//
// viser's client sends a number box's value on every keystroke (typing 0.35 sends 0, 0.3,
// 0.35; typing 120 sends 1, 12, 120), and the server's answer to each partial value fights
// the typing. This script stops the keystrokes' `input` events before React sees them (a
// capture listener on the document runs before React's listeners on its root), so the box
// keeps the typed text and nothing is sent; on Enter or blur it replays one `input` event,
// which React turns into exactly one value change sent to the server.
(function () {
  "use strict";
  const replayed = new WeakSet();
  let dirty = null; // the box with typed text not sent yet
  const isNumberBox = (el) =>
    el instanceof HTMLInputElement && el.classList.contains("mantine-NumberInput-input");

  document.addEventListener("input", (e) => {
    if (!isNumberBox(e.target) || replayed.has(e)) return;
    e.stopImmediatePropagation();
    if (dirty && dirty !== e.target) commit(dirty);
    dirty = e.target;
  }, true);

  // The box's formatter (react-number-format) reads an edit as the change between the
  // selection it recorded at the last keydown and the caret now, against the value it last
  // formatted. With the keystrokes held back, that record is the last typed key's caret: for
  // "0.3" typed over "0" it says "one character typed at index 2 of a 1-character value", an
  // edit past the end, which the formatter discards (the box snapped back to 0). So the replay
  // is preceded by a keydown with the whole text selected: the edit then reads "the whole
  // value replaced by the typed text", which is what the person did.
  function commit(el) {
    if (!el || dirty !== el) return;
    dirty = null;
    const end = el.value.length;
    try { el.setSelectionRange(0, end); } catch (_) { /* a detached box: replay anyway */ }
    el.dispatchEvent(new KeyboardEvent("keydown", { bubbles: true, key: "Unidentified" }));
    const ev = new Event("input", { bubbles: true });
    replayed.add(ev);
    el.dispatchEvent(ev);
    try { el.setSelectionRange(el.value.length, el.value.length); } catch (_) { /* blurred */ }
  }

  // Commit before the box's own key and blur handlers run (they would restore the old text).
  document.addEventListener("keydown", (e) => {
    if ((e.key === "Enter" || e.key === "Tab") && isNumberBox(e.target)) commit(e.target);
  }, true);
  document.addEventListener("pointerdown", (e) => {
    if (dirty && e.target !== dirty) commit(dirty);
  }, true);
  // Leaving a box sends what was typed and nothing else: the box's own blur handler would clamp the value to
  // its slider's ends and send that too (a slider spans a designer's range; the box takes any valid value,
  // which the server checks and answers).
  document.addEventListener("focusout", (e) => {
    if (!isNumberBox(e.target)) return;
    commit(e.target);
    e.stopImmediatePropagation();
  }, true);
  window.__decartCommitInputs = true;
})();

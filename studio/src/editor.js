// A plain textarea with a line-number gutter and a marker on the line of a syntax error.

const LINE_HEIGHT = 17; // px, as in studio.css
const PADDING_TOP = 6; // px

export class Editor {
  constructor(textarea, gutter, marker) {
    this.textarea = textarea;
    this.gutter = gutter;
    this.marker = marker;
    this.errorLine = null;
    textarea.addEventListener("input", () => { this.clearError(); this.renderGutter(); });
    textarea.addEventListener("scroll", () => this.sync());
    this.renderGutter();
  }

  get text() { return this.textarea.value; }

  set text(value) {
    this.textarea.value = value;
    this.clearError();
    this.renderGutter();
    this.textarea.scrollTop = 0;
  }

  renderGutter() {
    const lines = this.textarea.value.split("\n").length;
    const numbers = [];
    for (let i = 1; i <= lines; i++) {
      numbers.push(i === this.errorLine ? `<span class="err">${i}</span>` : String(i));
    }
    this.gutter.innerHTML = numbers.join("\n") + "\n\n";
    this.sync();
  }

  sync() {
    this.gutter.scrollTop = this.textarea.scrollTop;
    if (this.errorLine !== null) {
      const top = PADDING_TOP + (this.errorLine - 1) * LINE_HEIGHT - this.textarea.scrollTop;
      this.marker.style.top = `${top}px`;
    }
  }

  /** Mark `line` (1-based) and put the caret at `column` (1-based) of it. */
  showError(line, column) {
    this.errorLine = line;
    this.marker.hidden = false;
    this.marker.dataset.line = String(line);
    this.renderGutter();
    this.goTo(line, column, false);
  }

  clearError() {
    if (this.errorLine === null) return;
    this.errorLine = null;
    this.marker.hidden = true;
    delete this.marker.dataset.line;
    this.renderGutter();
  }

  goTo(line, column = 1, focus = true) {
    const lines = this.textarea.value.split("\n");
    let offset = 0;
    for (let i = 0; i < Math.min(line - 1, lines.length); i++) offset += lines[i].length + 1;
    offset += Math.max(0, column - 1);
    const wanted = (line - 1) * LINE_HEIGHT;
    const view = this.textarea.clientHeight - 2 * LINE_HEIGHT;
    if (wanted < this.textarea.scrollTop || wanted > this.textarea.scrollTop + view) {
      this.textarea.scrollTop = Math.max(0, wanted - view / 2);
    }
    if (focus) this.textarea.focus();
    this.textarea.setSelectionRange(offset, offset);
    this.sync();
  }
}

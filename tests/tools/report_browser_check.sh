#!/usr/bin/env bash
# Opens a report's index.html in headless Chromium, as a reader would, and checks what an XML parser cannot:
# every image decodes, every linked file loads, nothing logs to the console, and the page fits a laptop's
# width (1366 px) without a horizontal scroll bar. Saves a full-page screenshot.
#   report_browser_check.sh REPORT_DIR SCREENSHOT.png
# Exit 0: all good; 1: a problem (printed); 77: Chromium is not installed or cannot start here.
set -euo pipefail
report=$(cd "$1" && pwd)
shot=$2
width=1366
browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || { echo "report_browser_check: chromium is not installed (tools/setup.sh installs it)"; exit 77; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The report is checked from a copy with a page of ours beside it that loads it in a frame.
cp -r "$report" "$work/report"
cat > "$work/report/browser_check.html" <<EOF
<!DOCTYPE html><html><body>
<iframe id="page" src="index.html" style="width:${width}px;height:900px;border:0"></iframe>
<script>
const frame = document.getElementById('page');
function load(url) {  // XHR reads file: URLs where --allow-file-access-from-files is given; fetch does not
  return new Promise(done => {
    const x = new XMLHttpRequest();
    x.open('GET', url);
    x.responseType = 'arraybuffer';
    x.onload = () => done(x.response && x.response.byteLength > 0);
    x.onerror = () => done(false);
    x.send();
  });
}
frame.onload = async () => {
  const d = frame.contentDocument, w = frame.contentWindow;
  const images = [...d.images];
  await Promise.all(images.map(i => i.complete ? null : new Promise(r => { i.onload = i.onerror = r; })));
  const broken = images.filter(i => !(i.naturalWidth > 0)).map(i => i.getAttribute('src'));
  const hrefs = [...new Set([...d.querySelectorAll('a[href]')].map(a => a.getAttribute('href'))
                   .filter(h => !h.startsWith('#') && !/^[a-z]+:/.test(h)))];
  const missing = [];
  for (const h of hrefs) if (!(await load(h))) missing.push(h);
  const result = {images: images.length, broken, links: hrefs.length, missing,
                  scroll_width: d.documentElement.scrollWidth, client_width: d.documentElement.clientWidth,
                  height: d.documentElement.scrollHeight};
  document.body.setAttribute('data-result', JSON.stringify(result));
};
</script></body></html>
EOF

flags=(--headless --no-sandbox --disable-gpu --no-first-run --allow-file-access-from-files --hide-scrollbars
       --user-data-dir="$work/profile" --enable-logging=stderr --v=0)
if ! timeout 120 "$browser" "${flags[@]}" --virtual-time-budget=30000 --dump-dom \
     "file://$work/report/browser_check.html" > "$work/dom.html" 2> "$work/console.txt"; then
  if ! grep -q "data-result" "$work/dom.html" 2>/dev/null; then
    echo "report_browser_check: chromium did not start or did not finish:"; tail -5 "$work/console.txt"; exit 77
  fi
fi

python3 - "$work/dom.html" "$work/console.txt" "$work/height" <<'EOF'
import html, json, re, sys
dom, console_log, height_file = sys.argv[1:4]
m = re.search(r'data-result="([^"]*)"', open(dom).read())
if not m:
    sys.exit("report_browser_check: the page's check did not run (no result in the DOM)")
r = json.loads(html.unescape(m.group(1)))
problems = []
if r["broken"]:
    problems.append(f"images that do not decode: {r['broken']}")
if r["missing"]:
    problems.append(f"links to files that do not load: {r['missing']}")
if r["scroll_width"] > r["client_width"]:
    problems.append(f"the page is {r['scroll_width']} px wide in a {r['client_width']} px window (a horizontal scroll bar)")
# Messages of the report itself (our frame page logs nothing): console.log, errors, failed loads.
console = [l for l in open(console_log, errors="replace") if "CONSOLE" in l and "/report/" in l]
if console:
    problems.append("console messages:\n    " + "    ".join(console[:10]))
open(height_file, "w").write(str(r["height"]))
print(f"report_browser_check: {r['images']} images and {r['links']} linked files checked, "
      f"{r['scroll_width']} px wide in {r['client_width']}, {r['height']} px tall")
if problems:
    print("report_browser_check: " + "\n  ".join(problems))
    sys.exit(1)
EOF
timeout 120 "$browser" "${flags[@]}" --window-size="$width,$(cat "$work/height")" --screenshot="$work/shot.png" \
  "file://$work/report/index.html" 2>> "$work/console.txt" > /dev/null
cp "$work/shot.png" "$shot"
echo "report_browser_check: screenshot $shot"

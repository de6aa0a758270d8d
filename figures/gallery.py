"""Write ``docs/gallery.md``: every PNG in ``figures/`` with the command that regenerates it.

Run ``python figures/gallery.py`` after adding a figure; ``tests/test_gallery.py`` fails
when the page is out of date or a figure has no known generator.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
PAGE = HERE.parent / "docs" / "gallery.md"

#: file-name prefix -> (command that writes it, what it shows)
GENERATORS: dict[str, tuple[str, str]] = {
    "demo_bode": ("python -m jacobidiff demo",
                  "central Jacobi vs zero-phase Butterworth + difference tuned to 8 Hz"),
    "fig3_": ("python -m figures.chapter3", "the source's chapter-3 figures"),
    "fig4_1": ("python -m figures.chapter3", "tuning to 8 Hz for orders 0/1/2 (source Fig. 4.1)"),
    "modfunc_": ("python figures/modfunc_fig2_1.py",
                 "modulating-function filters (source Fig. 2.1, pass-band shift)"),
    "robid_online_": ("python figures/robid_online.py",
                      "online identification and control (source §3.4, chapter 5, §1.4, §2.3.3)"),
    "robid_": ("python figures/robid_tables.py", "offline identification tables 4.2/4.3"),
    "emps_": ("python figures/emps_validation.py", "EMPS cross test and re-simulation"),
    "closed_loop": ("python figures/closed_loop.py",
                    "PD loop: python-control model vs the compiled C differentiator"),
    "pareto": ("python figures/pareto.py",
               "non-dominated Jacobi designs at one cutoff (noise gain, delay, attenuation)"),
}


def generator(name: str) -> tuple[str, str]:
    """The command and description for the figure file ``name`` (longest prefix wins)."""
    matches = [p for p in GENERATORS if name.startswith(p)]
    if not matches:
        raise KeyError(f"no generator known for figures/{name}; add it to GENERATORS")
    return GENERATORS[max(matches, key=len)]


def render() -> str:
    lines = ["# Figure gallery", "",
             "Every figure of the project, with the command that regenerates it from the",
             "code and data it names (`python figures/gallery.py` rewrites this page).", ""]
    for png in sorted(HERE.glob("*.png")):
        command, what = generator(png.name)
        title = png.stem.replace("_", " ")
        lines += [f"## {title}", "", f"{what}; regenerate with `{command}`.", "",
                  f"![{title}](../figures/{png.name})", ""]
    return "\n".join(lines)


def main() -> int:
    PAGE.write_text(render())
    print(f"wrote {PAGE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

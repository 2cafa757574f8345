"""The ``skeletal`` command: parse arguments, call the library, write one file.

Every problem with the input ends in one line ``skeletal: error: …`` on
stderr and exit status 2; output files are written atomically, so a failed
run leaves none behind. Warnings (e.g. an SVG gradient drawn flat) are
printed as ``skeletal: warning: …`` lines after a successful run.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import warnings

import numpy as np

from skeletal.api import (
    DEFAULT_LIMIT,
    Application,
    apply,
    format_bytes,
    framed,
    library_sheet,
    library_strokes,
    load,
    load_stroke,
    parse_limit,
    save,
    work_budget,
)
from skeletal.defaults import (
    FLIP,
    JOINT,
    MITRE_LIMIT,
    SCALE,
    STYLE,
    TOLERANCE,
    BrushMode,
    Flip,
    Joint,
    StrokeStyle,
)
from skeletal.errors import InputError, SkeletalError, error_line
from skeletal.suggest import did_you_mean

#: Margin around an ``apply`` result, as a fraction of its larger side.
APPLY_MARGIN = 0.05


def _number(text: str, positive: bool = False) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or (positive and value <= 0):
        what = "a positive number" if positive else "a finite number"
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
    return value


def _positive(text: str) -> float:
    return _number(text, positive=True)


def _joint(text: str) -> str:
    return Joint.of(text) if text in Joint.accepted() else text  # argparse lists the choices


def _backbone(text: str) -> np.ndarray:
    parts = [p for p in text.replace(",", " ").split() if p]
    values = [_number(p) for p in parts] if len(parts) == 4 else []
    if len(values) != 4:
        raise argparse.ArgumentTypeError(f"expected four numbers x0,y0,x1,y1, got {text!r}")
    bb = np.array(values).reshape(2, 2)
    if np.hypot(*(bb[1] - bb[0])) <= 1e-12:
        raise argparse.ArgumentTypeError(f"expected two different points, got {text!r}")
    return bb


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        m = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if m:
            message += did_you_mean(m.group(1), re.findall(r"'([^']*)'", m.group(2)))
        raise _UsageError(message)


class _UsageError(Exception):
    pass


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="skeletal", description="Skeletal strokes: bend vector pictures "
                                                  "along paths.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    render = sub.add_parser("render", help="draw a document to SVG, PNG, PDF or geometry JSON")
    render.add_argument("document", help="the document (.json)")
    _output_options(render)
    render.set_defaults(run=_render)

    app = sub.add_parser("apply", help="apply one stroke along a path")
    app.add_argument("stroke_file", metavar="STROKE",
                     help="a stroke definition (.json or .svg), a document with its strokes, "
                          "or library:NAME (see 'skeletal strokes')")
    app.add_argument("--stroke", help="the stroke to use from a document with several")
    app.add_argument("--backbone", type=_backbone, metavar="X0,Y0,X1,Y1",
                     help="backbone of an SVG or library stroke, in its file's user units "
                          "(default: the file's backbone element)")
    app.add_argument("--thickness", type=_positive,
                     help="thickness of an SVG or library stroke, in its file's user units")
    app.add_argument("--path", required=True, help='SVG path data, e.g. "M 0 0 C 50 -40 …"')
    app.add_argument("--width", type=_number, help="page width of the stroke (default: its "
                                                 "thickness; negative flips it)")
    app.add_argument("--shear", type=_number, default=0.0, help="shear angle in degrees")
    app.add_argument("--style", choices=StrokeStyle.names(), default=STYLE)
    app.add_argument("--joint", type=_joint, choices=Joint.names(), default=JOINT)
    app.add_argument("--mitre-limit", type=_number, default=MITRE_LIMIT,
                     help="longest mitre, in widths, before a joint is bevelled")
    _brush_options(app)
    _output_options(app)
    app.set_defaults(run=_apply)

    strokes = sub.add_parser("strokes", help="list the built-in strokes (library:NAME), or "
                                             "draw a preview sheet of them")
    strokes.add_argument("--sheet", metavar="OUT",
                         help="also write a preview sheet: .png, .svg, .pdf or .json")
    strokes.add_argument("--scale", type=_positive, default=SCALE,
                         help="PNG pixels / PDF points per page unit of the sheet")
    strokes.set_defaults(run=_strokes)

    gallery = sub.add_parser("gallery", help="draw every figure of the paper from the gallery "
                                             "documents, with an index.html")
    gallery.add_argument("-o", "--output", required=True, metavar="DIR",
                         help="folder for NAME.svg, NAME.png and index.html")
    gallery.add_argument("--source", metavar="DIR",
                         help="folder of gallery documents (default: examples/gallery)")
    gallery.add_argument("--scale", type=_positive, default=SCALE,
                         help="PNG pixels per page unit")
    gallery.add_argument("--tolerance", type=_positive, default=TOLERANCE,
                         help="largest geometric error, in page units")
    gallery.add_argument("--thumbnails", type=_positive, metavar="PX",
                         help="write only PNG thumbnails this many pixels wide")
    gallery.set_defaults(run=_gallery)
    _edit_parser(sub)
    _font_parser(sub)
    _animate_parser(sub)
    _warning_options(parser, argparse.SUPPRESS)
    for command in sub.choices.values():
        _warning_options(command, argparse.SUPPRESS)
    parser.set_defaults(quiet=False, verbose=False)
    return parser


def _brush_options(parser: argparse.ArgumentParser) -> None:
    """Brush settings of ``apply`` (DESIGN §8)."""
    parser.add_argument("--mode", choices=BrushMode.names(),
                        help="stretch one copy along the path, or tile copies (default: the "
                             "stroke's own)")
    parser.add_argument("--spacing", type=_nonnegative, metavar="COPIES",
                        help="tile mode: keep copies at their length with gaps of at least "
                             "this many copy lengths (default: stretch copies to fit)")
    for end in ("start", "end", "corner"):
        parser.add_argument(f"--{end}-tile", metavar="STROKE",
                            help=f"tile mode: the stroke drawn at the path's {end}"
                                 f"{'s' if end == 'corner' else ''} (a file or library:NAME)")
    parser.add_argument("--flip", choices=Flip.names(), default=FLIP,
                        help="mirror the stroke along the path, across it, or both")
    parser.add_argument("--tint", metavar="COLOUR",
                        help="draw every colour as a tint of this CSS colour, by luminance")


def _nonnegative(text: str) -> float:
    value = _number(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number ≥ 0, got {text!r}")
    return value


def _warning_options(parser: argparse.ArgumentParser, default) -> None:
    """``--quiet`` / ``--verbose``, accepted before or after the subcommand."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("-q", "--quiet", action="store_true", default=default,
                       help="print no warnings")
    group.add_argument("-v", "--verbose", action="store_true", default=default,
                       help="print every element of grouped warnings on its own line")


# -- skeletal edit (the interactive editor, DESIGN §5) -----------------------------


def _edit_parser(sub) -> None:
    edit = sub.add_parser("edit", help="draw with skeletal strokes in the browser, editing a "
                                       "document in place")
    edit.add_argument("document", nargs="?", default="drawing.json",
                      help="the document (.json), created on the first change if missing "
                           "(default: drawing.json)")
    edit.add_argument("--port", type=int, help="port on 127.0.0.1 (default: any free one)")
    edit.add_argument("--no-browser", dest="browser", action="store_false",
                      help="do not open the page in the default browser")
    edit.set_defaults(run=_edit)


def _edit(args) -> None:
    from skeletal.editor.server import run

    if args.port is not None and not 0 < args.port < 65536:
        raise InputError(f"expected a port from 1 to 65535, got {args.port}", "--port")
    try:
        run(args.document, args.port, args.browser)
    except KeyboardInterrupt:
        pass


def _animate_parser(sub) -> None:
    anim = sub.add_parser("animate", help="render an animated document (with a timeline) to "
                                          "GIF, MP4, WebM, animated SVG or a folder of PNGs")
    anim.add_argument("document", help="the document (.json) with a \"timeline\"")
    anim.add_argument("-o", "--output", required=True, metavar="OUT",
                      help="OUT.gif, OUT.mp4, OUT.webm, OUT.svg, or DIR/ for numbered PNGs")
    anim.add_argument("--fps", type=_positive, help="frames per second (default: the "
                                                    "timeline's)")
    anim.add_argument("--from", dest="start", type=_number, metavar="T",
                      help="first time to render, in seconds (default 0)")
    anim.add_argument("--to", dest="stop", type=_number, metavar="T",
                      help="render frames before this time, in seconds (default: the end)")
    anim.add_argument("--scale", type=_positive, default=1.0, help="pixels per page unit")
    anim.add_argument("--tolerance", type=_positive, default=TOLERANCE,
                      help="largest geometric error, in page units")
    where = anim.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_count, metavar="N",
                       help="render frames on a local Dask cluster of N processes")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="render frames on an existing Dask cluster (e.g. tcp://host:8786)")
    anim.set_defaults(run=_animate)


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number ≥ 1, got {text!r}")
    return value


def _animate(args) -> None:
    from skeletal.animate.render import animate

    animate(args.document, args.output, fps=args.fps, start=args.start, stop=args.stop,
            scale=args.scale, tolerance=args.tolerance, workers=args.workers,
            scheduler=args.scheduler)


# -- skeletal font -------------------------------------------------------------------


def _font_parser(sub) -> None:
    font = sub.add_parser("font", help="build a font (UFO, OTF, TTF or variable TTF) from a "
                                       "font design")
    font.add_argument("design", nargs="?", help="the font design (.json, see docs/fonts.md)")
    font.add_argument("--hanzi", metavar="DIR",
                      help="instead of a design: a CJK font from the stroke medians of the "
                           "hanzi-writer-data package in DIR")
    font.add_argument("--chars", help="with --hanzi: only these characters")
    font.add_argument("--design-out", metavar="JSON",
                      help="with --hanzi: also write the generated font design")
    font.add_argument("-o", "--output", required=True,
                      help="output: NAME.ufo (folder), NAME.otf or NAME.ttf")
    font.add_argument("--variable", action="store_true",
                      help="a variable TTF from the design's masters (with .ufo: one UFO "
                           "per master and a .designspace)")
    font.add_argument("--tolerance", type=_positive, default=None,
                      help="largest outline error before rounding, in font units "
                           "(default 0.1)")
    where = font.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_count, metavar="N",
                       help="build glyphs on a local Dask cluster of N processes")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="build glyphs on an existing Dask cluster (e.g. tcp://host:8786)")
    font.set_defaults(run=_font)


def _font(args) -> None:
    from skeletal.font import build, load_design
    from skeletal.font.glyphs import TOLERANCE

    if args.hanzi is not None:
        from skeletal.font.cjk import build_cjk

        if args.design is not None or args.variable:
            raise _UsageError("--hanzi builds a static font of its own; give no design "
                              "and no --variable")
        print(build_cjk(args.hanzi, args.output, chars=args.chars, workers=args.workers,
                        scheduler=args.scheduler, design_out=args.design_out))
        return
    if args.design is None:
        raise _UsageError("the following arguments are required: design (or --hanzi DIR)")
    parallel = args.workers is not None or args.scheduler is not None  # workers check glyphs
    design = load_design(args.design, check_glyphs=not parallel)
    tolerance = TOLERANCE if args.tolerance is None else args.tolerance
    build(design, args.output, variable=args.variable, tolerance=tolerance,
          workers=args.workers, scheduler=args.scheduler)


def _output_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("-o", "--output", required=True,
                        help="output file: .svg, .png, .pdf or .json (geometry)")
    parser.add_argument("--scale", type=_positive, default=SCALE,
                        help="PNG pixels / PDF points per page unit")
    parser.add_argument("--tolerance", type=_positive, default=TOLERANCE,
                        help="largest geometric error, in page units")
    parser.add_argument("--no-fit", dest="fit", action="store_false",
                        help="write polylines to SVG instead of fitted curves")
    _limit_option(parser)


def _limit_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--limit", type=_limit, default=None, metavar="SIZE",
                        help="work budget of the document, as estimated memory, e.g. 4G "
                             f"(default {format_bytes(DEFAULT_LIMIT)}; DESIGN §9)")


def _limit(text: str) -> float:
    try:
        return parse_limit(text)
    except InputError as e:
        raise argparse.ArgumentTypeError(e.message) from None


def _render(args) -> None:
    document = load(args.document)
    save(document, args.output, fit=args.fit, tolerance=args.tolerance, scale=args.scale)


def _apply(args) -> None:
    try:
        stroke = load_stroke(args.stroke_file, args.stroke, backbone=args.backbone,
                             thickness=args.thickness)
    except InputError as e:
        if e.where not in ("backbone", "thickness"):
            raise
        raise InputError(e.message, "--" + e.where) from None
    params = {"width": args.width, "shear": args.shear, "style": args.style,
              "joint": args.joint, "mitre_limit": args.mitre_limit, "tolerance": args.tolerance,
              "mode": args.mode, "spacing": args.spacing, "flip": args.flip, "tint": args.tint}
    for key in ("start_tile", "end_tile", "corner_tile"):
        name = getattr(args, key)
        if name is not None:
            try:
                params[key] = load_stroke(name)
            except InputError as e:
                raise InputError(e.message, f"--{key.replace('_', '-')} {e.where or name}") \
                    from None
    try:
        app = Application(stroke, args.path, **params)
    except InputError as e:
        where = ("--path" if e.where is None or e.where == "path"
                 else "--" + e.where.replace("_", "-"))
        raise InputError(e.message, where) from None
    picture, canvas = framed(apply(app), margin=APPLY_MARGIN)
    save(picture, args.output, fit=args.fit, tolerance=args.tolerance, scale=args.scale,
         canvas=canvas)


def _strokes(args) -> None:
    strokes = library_strokes()
    pad = max(len(n) for n, _ in strokes)
    if args.sheet is not None:
        picture, canvas = library_sheet([n for n, _ in strokes])
        save(picture, args.sheet, canvas=canvas, scale=args.scale)
    for name, description in strokes:
        print(f"{name.ljust(pad)}  {description}")


def _gallery(args) -> None:
    from skeletal import gallery

    if args.thumbnails is not None:
        gallery.write_thumbnails(args.output, args.source, width=args.thumbnails,
                                 tolerance=args.tolerance)
        return
    written = gallery.render_gallery(args.output, args.source, scale=args.scale,
                                     tolerance=args.tolerance)
    print(written[-1])




def _print_warnings(caught, quiet: bool, verbose: bool) -> None:
    """One ``skeletal: warning:`` line per warning (grouped SVG import warnings count
    their elements); with ``verbose`` one per element; none with ``quiet``."""
    if quiet:
        return
    for w in caught:
        lines = getattr(w.message, "lines", None) if verbose else None
        for line in lines or (str(w.message),):
            print(f"skeletal: warning: {' '.join(str(line).split())}", file=sys.stderr)


#: Exit status of an internal error (a bug: never the input's fault).
INTERNAL_ERROR = 70


def main(argv: list[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); the exit status:
    0, 2 for bad input (one line naming the file and the place), or
    :data:`INTERNAL_ERROR` for a bug (one line, no traceback)."""
    try:
        args = _parser().parse_args(argv)
        with warnings.catch_warnings(record=True) as caught, np.errstate(all="ignore"), \
                work_budget(getattr(args, "limit", None)):
            warnings.simplefilter("always")
            args.run(args)
        _print_warnings(caught, args.quiet, args.verbose)
    except SystemExit as e:  # --help
        return int(e.code or 0)
    except _UsageError as e:
        print(f"skeletal: error: {e}", file=sys.stderr)
        return 2
    except (SkeletalError, OSError, RecursionError) as e:
        print(f"skeletal: error: {error_line(e)}", file=sys.stderr)
        return 2
    except Exception as e:  # a bug; reported in one line, never as a traceback
        print(f"skeletal: internal error: {type(e).__name__}: {' '.join(str(e).split())[:300]}",
              file=sys.stderr)
        return INTERNAL_ERROR
    return 0

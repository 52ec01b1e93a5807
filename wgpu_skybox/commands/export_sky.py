"""``wgpu-skybox export-sky OUT``: any sky as images (faces, a cross, a panorama)."""

from __future__ import annotations

from ..runtime.messages import shown_path
from .options import (
    UsageError,
    add_colour_options,
    add_device_options,
    add_knob_option,
    add_sky_image,
    knobs,
    positive_count,
    scene_and_settings,
)

NAME = "export-sky"
# The knob groups (settings.KNOB_GROUPS) that change the sky's images, by the section of
# --help that offers them: nothing about the frame.
EXPORT_GROUPS = {
    "the procedural sky's bake (defaults are the seed's)": ("cube", "sun"),
    "the atmosphere's integration": ("atmosphere", "multiple scattering"),
}


def add_parser(commands) -> None:
    """The export-sky command's options: only what changes the sky."""
    from ..model.choices import EXPORT_LAYOUTS

    export = commands.add_parser(
        "export-sky",
        help="write the sky as images (six faces, a cross or a panorama)",
        description="Write the scene's sky, the procedural one included, as images in "
        "three.js's orientation, so it can be used in other tools and loaded back.",
    )
    export.add_argument(
        "out",
        metavar="OUT",
        help="a folder for faces, else a .png, .exr or .hdr file (cross, equirect)",
    )
    export.add_argument(
        "--layout",
        choices=EXPORT_LAYOUTS,
        required=True,
        help="six face images, a 4:3 cross, or a 2:1 panorama four faces wide (no default)",
    )
    export.add_argument(
        "--size",
        type=positive_count,
        metavar="N",
        help="the face size (default the sky's own; a panorama is 4N x 2N)",
    )
    _add_export_options(export)
    export.add_argument(
        "--with-sun",
        action="store_true",
        help="a physical sky: bake its sun's disc into the images (as --sun-disc baked), "
        "for tools that do not draw it from the sun's record; by default the images hold "
        "the sky alone and NAME.sun.json (and an .exr's header) records the sun",
    )


def _add_export_options(parser) -> None:
    """What changes an exported sky: where it comes from and how it is made, and the
    tone map of an 8-bit file of an HDR sky; nothing about the frame."""
    from ..model.choices import IMAGE_FORMATS

    add_device_options(parser)
    parser.add_argument("--scene", metavar="FILE", help="a TOML scene file (default: the seed's)")
    add_sky_image(parser)
    parser.add_argument(
        "--image-format",
        choices=IMAGE_FORMATS,
        help="--layout faces: the face files' format (default png for an 8-bit sky, exr "
        "for a float one); a cross or panorama takes OUT's suffix",
    )
    add_colour_options(parser, "an 8-bit PNG of the sky")
    for title, groups in EXPORT_GROUPS.items():  # the knobs, declared once in settings.py
        section = parser.add_argument_group(title)
        for group in groups:
            for knob in knobs(NAME, group):
                add_knob_option(section, knob, knob.metadata["export_help"])


def run(args) -> None:
    from ..outputs.sky_export import export_sky

    if args.with_sun and args.sun_disc == "drawn":  # both said, and they disagree
        raise UsageError(
            "--with-sun bakes the sun's disc into the images and --sun-disc drawn leaves it "
            "out: give one of them"
        )
    scene, settings = scene_and_settings(args)
    if args.size is not None:
        if scene.sky is None:
            raise UsageError("--size needs a scene with a sky")
        scene = scene.with_sky(face_size=args.size)
    written = export_sky(
        args.out,
        args.layout,
        scene,
        settings,
        image_format=args.image_format,
        tone_map=args.tone_map,
        exposure=args.exposure,
        with_sun=args.with_sun,
    )
    print(f"wrote {', '.join(map(shown_path, written))}")

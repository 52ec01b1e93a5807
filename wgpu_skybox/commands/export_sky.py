"""``wgpu-skybox export-sky OUT``: any sky as images (faces, a cross, a panorama)."""

from __future__ import annotations

from ..runtime.messages import shown_path
from .options import (
    UsageError,
    add_colour_options,
    add_device_options,
    add_sky_image,
    knobs,
    positive_count,
    scene_and_settings,
)

NAME = "export-sky"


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


def _add_export_options(parser) -> None:
    """What changes an exported sky: where it comes from and how it is made, and the
    tone map of an 8-bit file of an HDR sky; nothing about the frame."""
    from ..model.choices import IMAGE_FORMATS
    from ..model.settings import BAKE_MODES, SEED_SETTINGS
    from ..skies.texels import QUANTIZE_MODES, SUN_EDGE_MODES, TEXEL_FORMATS

    seed = SEED_SETTINGS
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
    sky = parser.add_argument_group("the procedural sky's bake (defaults are the seed's)")
    sky.add_argument(
        "--texel-format",
        choices=TEXEL_FORMATS,
        help="the cube's texel format; a float one exports as .exr or .hdr, and for "
        f"HDR images rgba32float keeps values beyond half floats (default {seed.texel_format})",
    )
    sky.add_argument(
        "--quantize",
        choices=QUANTIZE_MODES,
        help=f"how the bake rounds to the format (default {seed.quantize})",
    )
    sky.add_argument(
        "--bake",
        choices=BAKE_MODES,
        help=f"bake with numpy or a compute shader (default {seed.bake})",
    )
    sky.add_argument(
        "--sun-edge",
        choices=SUN_EDGE_MODES,
        help=f"the sun disc's edge as a step, or its share of each texel (default {seed.sun_edge})",
    )
    physical = parser.add_argument_group("the atmosphere's integration")
    for knob in knobs():  # its knobs, declared once in settings.py
        if knob.name.split("_")[0] in ("atmosphere", "transmittance", "multiscatter"):
            default = getattr(seed, knob.name)
            physical.add_argument(
                "--" + knob.name.replace("_", "-"),
                type=positive_count,
                metavar=knob.metadata["metavar"],
                help=f"{knob.metadata['help']} (default {default})",
            )


def run(args) -> None:
    from ..outputs.sky_export import export_sky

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
    )
    print(f"wrote {', '.join(map(shown_path, written))}")

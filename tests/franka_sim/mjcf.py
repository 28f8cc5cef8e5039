"""Compiles the project's Panda URDF into the MJCF franka-sim loads through $FR3_MJCF.

franka-sim fetches its arm from MuJoCo Menagerie unless told otherwise; with no network the
arm is built here from assets/franka_panda: MuJoCo reads the URDF (collision meshes, inertias
balanced, visuals dropped) and writes the model it compiled.

Usage: python mjcf.py URDF OUT.xml
"""

import os
import sys
import tempfile
import xml.etree.ElementTree as ET

import mujoco

COMPILER = (
    '<mujoco><compiler meshdir="meshes/collision" balanceinertia="true" '
    'discardvisual="true"/></mujoco>'
)


def main(urdf_path: str, out_path: str) -> None:
    with open(urdf_path, encoding="utf-8") as f:
        text = f.read()
    start = text.find("<robot")
    end = text.find(">", start)
    if start < 0 or end < 0:
        sys.exit(f"{urdf_path}: no <robot> element")
    text = text[: end + 1] + COMPILER + text[end + 1 :]
    # MuJoCo resolves meshdir against the file it reads: write beside the URDF's meshes.
    folder = os.path.dirname(os.path.abspath(urdf_path))
    with tempfile.NamedTemporaryFile(
        "w", suffix=".urdf", dir=folder, delete=False, encoding="utf-8"
    ) as tmp:
        tmp.write(text)
    try:
        model = mujoco.MjModel.from_xml_path(tmp.name)
    finally:
        os.unlink(tmp.name)
    joints = [model.joint(i).name for i in range(model.njnt)]
    arm = [
        j
        for j in joints
        if "finger" not in j and j.endswith(tuple(f"joint{k}" for k in range(1, 8)))
    ]
    if len(arm) != 7:
        sys.exit(f"{urdf_path}: expected 7 arm joints ending in joint1..joint7, found {arm}")
    partial = out_path + ".part"
    mujoco.mj_saveLastXML(partial, model)
    # The saved model names its meshes relative to a mesh folder: point it at the assets.
    tree = ET.parse(partial)
    compiler = tree.getroot().find("compiler")
    if compiler is None:
        compiler = ET.SubElement(tree.getroot(), "compiler")
    compiler.set("meshdir", os.path.join(folder, "meshes", "collision"))
    # A URDF has no rotor inertia or joint friction; without them franka-sim's joint
    # impedance drives the light wrist and the elbow's null space into a 1 kHz chatter.
    # Franka's motors, as MuJoCo Menagerie models them: armature 0.1, damping 1.
    for joint in tree.getroot().iter("joint"):
        if joint.get("name") in arm:
            joint.set("armature", "0.1")
            joint.set("damping", "1")
    tree.write(partial)
    os.replace(partial, out_path)
    print(f"{out_path}: {model.njnt} joints ({', '.join(arm)}), {model.nmesh} meshes")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])

<?xml version="1.0" encoding="UTF-8"?>
<!-- roadschool town "suburb": unsignalised. Main Street runs west-east (W..E) and has
     priority; residential streets to the north (K*, Crescent loop via C) and south (L). -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="W" x="-450" y="0" type="priority" fringe="outer"/> <!-- west fringe (Main St) -->
    <node id="J1" x="-250" y="0" type="priority"/> <!-- T: Main St / Oak St, Oak yields -->
    <node id="J2" x="0" y="0" type="priority_stop"/> <!-- Main St / Elm St, stop signs on Elm -->
    <node id="J3" x="250" y="0" type="priority"/> <!-- Main St / Pine St / Lakeview Dr, side roads yield -->
    <node id="E" x="450" y="0" type="priority" fringe="outer"/> <!-- east fringe (Main St) -->
    <node id="K1" x="-250" y="200" type="right_before_left"/> <!-- T: Oak St / Birch St / Crescent, right before left -->
    <node id="K2" x="0" y="200" type="priority"/> <!-- Elm St / Birch St, Birch yields -->
    <node id="K3" x="250" y="200" type="priority"/> <!-- T: Crescent / Pine St / Birch St, Birch yields -->
    <node id="C" x="0" y="450" type="priority_stop"/> <!-- Crescent / Elm St, stop signs on Elm -->
    <node id="N" x="0" y="600" type="priority" fringe="outer"/> <!-- north fringe (Elm St) -->
    <node id="L" x="0" y="-250" type="priority"/> <!-- T: Elm St / Lakeview Dr, Lakeview yields -->
    <node id="S" x="0" y="-400" type="priority" fringe="outer"/> <!-- south fringe (Elm St) -->
</nodes>

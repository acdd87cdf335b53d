<?xml version="1.0" encoding="UTF-8"?>
<!-- roadschool town "highway": a 3.6 km motorway, 3 lanes per direction at 120 km/h, with two
     diamond interchanges A (x=1200) and B (x=2400). Eastbound (EB) nodes lie at y=-2, westbound (WB)
     at y=+2 (4 m median). Node ids: <dir><d|x|m|t><interchange> = deceleration lane start, off-ramp
     diverge, on-ramp merge, acceleration lane end. Each crossroad passes over the motorway
     on a bridge (z = 5.5 m) between its ramp terminals AS/AN and BS/BN, each an actuated signal. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="EBw" x="0" y="-2" type="priority" fringe="outer"/> <!-- EB start (fringe) -->
    <node id="EBdA" x="800" y="-2" type="priority"/> <!-- EB deceleration lane starts (interchange A) -->
    <node id="EBxA" x="950" y="-2" type="priority"/> <!-- EB off-ramp diverges (interchange A) -->
    <node id="EBmA" x="1450" y="-2" type="priority"/> <!-- EB on-ramp merges (interchange A) -->
    <node id="EBtA" x="1700" y="-2" type="priority"/> <!-- EB acceleration lane ends (interchange A) -->
    <node id="EBdB" x="2000" y="-2" type="priority"/> <!-- EB deceleration lane starts (interchange B) -->
    <node id="EBxB" x="2150" y="-2" type="priority"/> <!-- EB off-ramp diverges (interchange B) -->
    <node id="EBmB" x="2650" y="-2" type="priority"/> <!-- EB on-ramp merges (interchange B) -->
    <node id="EBtB" x="2900" y="-2" type="priority"/> <!-- EB acceleration lane ends (interchange B) -->
    <node id="EBe" x="3600" y="-2" type="priority" fringe="outer"/> <!-- EB end (fringe) -->
    <node id="WBe" x="3600" y="2" type="priority" fringe="outer"/> <!-- WB start (fringe) -->
    <node id="WBdB" x="2800" y="2" type="priority"/> <!-- WB deceleration lane starts (interchange B) -->
    <node id="WBxB" x="2650" y="2" type="priority"/> <!-- WB off-ramp diverges (interchange B) -->
    <node id="WBmB" x="2150" y="2" type="priority"/> <!-- WB on-ramp merges (interchange B) -->
    <node id="WBtB" x="1900" y="2" type="priority"/> <!-- WB acceleration lane ends (interchange B) -->
    <node id="WBdA" x="1600" y="2" type="priority"/> <!-- WB deceleration lane starts (interchange A) -->
    <node id="WBxA" x="1450" y="2" type="priority"/> <!-- WB off-ramp diverges (interchange A) -->
    <node id="WBmA" x="950" y="2" type="priority"/> <!-- WB on-ramp merges (interchange A) -->
    <node id="WBtA" x="700" y="2" type="priority"/> <!-- WB acceleration lane ends (interchange A) -->
    <node id="WBw" x="0" y="2" type="priority" fringe="outer"/> <!-- WB end (fringe) -->
    <node id="ASf" x="1200" y="-400" type="priority" fringe="outer"/> <!-- interchange A crossroad, south fringe -->
    <node id="AS" x="1200" y="-100" type="traffic_light" tlType="actuated"/> <!-- interchange A south ramp terminal (EB ramps), actuated signal -->
    <node id="AN" x="1200" y="100" type="traffic_light" tlType="actuated"/> <!-- interchange A north ramp terminal (WB ramps), actuated signal -->
    <node id="ANf" x="1200" y="400" type="priority" fringe="outer"/> <!-- interchange A crossroad, north fringe -->
    <node id="BSf" x="2400" y="-400" type="priority" fringe="outer"/> <!-- interchange B crossroad, south fringe -->
    <node id="BS" x="2400" y="-100" type="traffic_light" tlType="actuated"/> <!-- interchange B south ramp terminal (EB ramps), actuated signal -->
    <node id="BN" x="2400" y="100" type="traffic_light" tlType="actuated"/> <!-- interchange B north ramp terminal (WB ramps), actuated signal -->
    <node id="BNf" x="2400" y="400" type="priority" fringe="outer"/> <!-- interchange B crossroad, north fringe -->
</nodes>

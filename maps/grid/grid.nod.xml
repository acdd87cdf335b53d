<?xml version="1.0" encoding="UTF-8"?>
<!-- roadschool town "grid": 4x4 signalised junctions A0..D3 (column letter, row digit),
     150 m apart; fringe dead ends W*, E*, S*, N* 100 m outside the grid.
     Nodes named <edge>t start the 50 m three-lane approach (left-turn bay) of that edge. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="A0" x="0" y="0" type="traffic_light"/>
    <node id="A1" x="0" y="150" type="traffic_light"/>
    <node id="A2" x="0" y="300" type="traffic_light"/>
    <node id="A3" x="0" y="450" type="traffic_light"/>
    <node id="B0" x="150" y="0" type="traffic_light"/>
    <node id="B1" x="150" y="150" type="traffic_light"/>
    <node id="B2" x="150" y="300" type="traffic_light"/>
    <node id="B3" x="150" y="450" type="traffic_light"/>
    <node id="C0" x="300" y="0" type="traffic_light"/>
    <node id="C1" x="300" y="150" type="traffic_light"/>
    <node id="C2" x="300" y="300" type="traffic_light"/>
    <node id="C3" x="300" y="450" type="traffic_light"/>
    <node id="D0" x="450" y="0" type="traffic_light"/>
    <node id="D1" x="450" y="150" type="traffic_light"/>
    <node id="D2" x="450" y="300" type="traffic_light"/>
    <node id="D3" x="450" y="450" type="traffic_light"/>
    <node id="E0" x="550" y="0" type="priority" fringe="outer"/>
    <node id="E1" x="550" y="150" type="priority" fringe="outer"/>
    <node id="E2" x="550" y="300" type="priority" fringe="outer"/>
    <node id="E3" x="550" y="450" type="priority" fringe="outer"/>
    <node id="NA" x="0" y="550" type="priority" fringe="outer"/>
    <node id="NB" x="150" y="550" type="priority" fringe="outer"/>
    <node id="NC" x="300" y="550" type="priority" fringe="outer"/>
    <node id="ND" x="450" y="550" type="priority" fringe="outer"/>
    <node id="SA" x="0" y="-100" type="priority" fringe="outer"/>
    <node id="SB" x="150" y="-100" type="priority" fringe="outer"/>
    <node id="SC" x="300" y="-100" type="priority" fringe="outer"/>
    <node id="SD" x="450" y="-100" type="priority" fringe="outer"/>
    <node id="W0" x="-100" y="0" type="priority" fringe="outer"/>
    <node id="W1" x="-100" y="150" type="priority" fringe="outer"/>
    <node id="W2" x="-100" y="300" type="priority" fringe="outer"/>
    <node id="W3" x="-100" y="450" type="priority" fringe="outer"/>
    <node id="A0A1t" x="0" y="100" type="priority"/>
    <node id="A0B0t" x="100" y="0" type="priority"/>
    <node id="A1A0t" x="0" y="50" type="priority"/>
    <node id="A1A2t" x="0" y="250" type="priority"/>
    <node id="A1B1t" x="100" y="150" type="priority"/>
    <node id="A2A1t" x="0" y="200" type="priority"/>
    <node id="A2A3t" x="0" y="400" type="priority"/>
    <node id="A2B2t" x="100" y="300" type="priority"/>
    <node id="A3A2t" x="0" y="350" type="priority"/>
    <node id="A3B3t" x="100" y="450" type="priority"/>
    <node id="B0A0t" x="50" y="0" type="priority"/>
    <node id="B0B1t" x="150" y="100" type="priority"/>
    <node id="B0C0t" x="250" y="0" type="priority"/>
    <node id="B1A1t" x="50" y="150" type="priority"/>
    <node id="B1B0t" x="150" y="50" type="priority"/>
    <node id="B1B2t" x="150" y="250" type="priority"/>
    <node id="B1C1t" x="250" y="150" type="priority"/>
    <node id="B2A2t" x="50" y="300" type="priority"/>
    <node id="B2B1t" x="150" y="200" type="priority"/>
    <node id="B2B3t" x="150" y="400" type="priority"/>
    <node id="B2C2t" x="250" y="300" type="priority"/>
    <node id="B3A3t" x="50" y="450" type="priority"/>
    <node id="B3B2t" x="150" y="350" type="priority"/>
    <node id="B3C3t" x="250" y="450" type="priority"/>
    <node id="C0B0t" x="200" y="0" type="priority"/>
    <node id="C0C1t" x="300" y="100" type="priority"/>
    <node id="C0D0t" x="400" y="0" type="priority"/>
    <node id="C1B1t" x="200" y="150" type="priority"/>
    <node id="C1C0t" x="300" y="50" type="priority"/>
    <node id="C1C2t" x="300" y="250" type="priority"/>
    <node id="C1D1t" x="400" y="150" type="priority"/>
    <node id="C2B2t" x="200" y="300" type="priority"/>
    <node id="C2C1t" x="300" y="200" type="priority"/>
    <node id="C2C3t" x="300" y="400" type="priority"/>
    <node id="C2D2t" x="400" y="300" type="priority"/>
    <node id="C3B3t" x="200" y="450" type="priority"/>
    <node id="C3C2t" x="300" y="350" type="priority"/>
    <node id="C3D3t" x="400" y="450" type="priority"/>
    <node id="D0C0t" x="350" y="0" type="priority"/>
    <node id="D0D1t" x="450" y="100" type="priority"/>
    <node id="D1C1t" x="350" y="150" type="priority"/>
    <node id="D1D0t" x="450" y="50" type="priority"/>
    <node id="D1D2t" x="450" y="250" type="priority"/>
    <node id="D2C2t" x="350" y="300" type="priority"/>
    <node id="D2D1t" x="450" y="200" type="priority"/>
    <node id="D2D3t" x="450" y="400" type="priority"/>
    <node id="D3C3t" x="350" y="450" type="priority"/>
    <node id="D3D2t" x="450" y="350" type="priority"/>
    <node id="E0D0t" x="500" y="0" type="priority"/>
    <node id="E1D1t" x="500" y="150" type="priority"/>
    <node id="E2D2t" x="500" y="300" type="priority"/>
    <node id="E3D3t" x="500" y="450" type="priority"/>
    <node id="NAA3t" x="0" y="500" type="priority"/>
    <node id="NBB3t" x="150" y="500" type="priority"/>
    <node id="NCC3t" x="300" y="500" type="priority"/>
    <node id="NDD3t" x="450" y="500" type="priority"/>
    <node id="SAA0t" x="0" y="-50" type="priority"/>
    <node id="SBB0t" x="150" y="-50" type="priority"/>
    <node id="SCC0t" x="300" y="-50" type="priority"/>
    <node id="SDD0t" x="450" y="-50" type="priority"/>
    <node id="W0A0t" x="-50" y="0" type="priority"/>
    <node id="W1A1t" x="-50" y="150" type="priority"/>
    <node id="W2A2t" x="-50" y="300" type="priority"/>
    <node id="W3A3t" x="-50" y="450" type="priority"/>
</nodes>

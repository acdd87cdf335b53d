<?xml version="1.0" encoding="UTF-8"?>
<!-- Edge "UV" runs from node U to node V. Before every signalised junction V the link is split:
     "UV" (2 lanes) ends at node "UVt", then "UVt" (3 lanes) reaches V; its lane 2 is the
     left-turn bay and sits in the 3.2 m median (shapes are offset +-1.6 m from the street axis). -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="A0A1" from="A0" to="A0A1t" type="street" shape="1.6,0 1.6,100"/>
    <edge id="A0A1t" from="A0A1t" to="A1" type="street" numLanes="3" shape="-1.6,100 -1.6,150"/>
    <edge id="A0B0" from="A0" to="A0B0t" type="street" shape="0,-1.6 100,-1.6"/>
    <edge id="A0B0t" from="A0B0t" to="B0" type="street" numLanes="3" shape="100,1.6 150,1.6"/>
    <edge id="A0SA" from="A0" to="SA" type="street" shape="-1.6,0 -1.6,-100"/>
    <edge id="A0W0" from="A0" to="W0" type="street" shape="0,1.6 -100,1.6"/>
    <edge id="A1A0" from="A1" to="A1A0t" type="street" shape="-1.6,150 -1.6,50"/>
    <edge id="A1A0t" from="A1A0t" to="A0" type="street" numLanes="3" shape="1.6,50 1.6,0"/>
    <edge id="A1A2" from="A1" to="A1A2t" type="street" shape="1.6,150 1.6,250"/>
    <edge id="A1A2t" from="A1A2t" to="A2" type="street" numLanes="3" shape="-1.6,250 -1.6,300"/>
    <edge id="A1B1" from="A1" to="A1B1t" type="street" shape="0,148.4 100,148.4"/>
    <edge id="A1B1t" from="A1B1t" to="B1" type="street" numLanes="3" shape="100,151.6 150,151.6"/>
    <edge id="A1W1" from="A1" to="W1" type="street" shape="0,151.6 -100,151.6"/>
    <edge id="A2A1" from="A2" to="A2A1t" type="street" shape="-1.6,300 -1.6,200"/>
    <edge id="A2A1t" from="A2A1t" to="A1" type="street" numLanes="3" shape="1.6,200 1.6,150"/>
    <edge id="A2A3" from="A2" to="A2A3t" type="street" shape="1.6,300 1.6,400"/>
    <edge id="A2A3t" from="A2A3t" to="A3" type="street" numLanes="3" shape="-1.6,400 -1.6,450"/>
    <edge id="A2B2" from="A2" to="A2B2t" type="street" shape="0,298.4 100,298.4"/>
    <edge id="A2B2t" from="A2B2t" to="B2" type="street" numLanes="3" shape="100,301.6 150,301.6"/>
    <edge id="A2W2" from="A2" to="W2" type="street" shape="0,301.6 -100,301.6"/>
    <edge id="A3A2" from="A3" to="A3A2t" type="street" shape="-1.6,450 -1.6,350"/>
    <edge id="A3A2t" from="A3A2t" to="A2" type="street" numLanes="3" shape="1.6,350 1.6,300"/>
    <edge id="A3B3" from="A3" to="A3B3t" type="street" shape="0,448.4 100,448.4"/>
    <edge id="A3B3t" from="A3B3t" to="B3" type="street" numLanes="3" shape="100,451.6 150,451.6"/>
    <edge id="A3NA" from="A3" to="NA" type="street" shape="1.6,450 1.6,550"/>
    <edge id="A3W3" from="A3" to="W3" type="street" shape="0,451.6 -100,451.6"/>
    <edge id="B0A0" from="B0" to="B0A0t" type="street" shape="150,1.6 50,1.6"/>
    <edge id="B0A0t" from="B0A0t" to="A0" type="street" numLanes="3" shape="50,-1.6 0,-1.6"/>
    <edge id="B0B1" from="B0" to="B0B1t" type="street" shape="151.6,0 151.6,100"/>
    <edge id="B0B1t" from="B0B1t" to="B1" type="street" numLanes="3" shape="148.4,100 148.4,150"/>
    <edge id="B0C0" from="B0" to="B0C0t" type="street" shape="150,-1.6 250,-1.6"/>
    <edge id="B0C0t" from="B0C0t" to="C0" type="street" numLanes="3" shape="250,1.6 300,1.6"/>
    <edge id="B0SB" from="B0" to="SB" type="street" shape="148.4,0 148.4,-100"/>
    <edge id="B1A1" from="B1" to="B1A1t" type="street" shape="150,151.6 50,151.6"/>
    <edge id="B1A1t" from="B1A1t" to="A1" type="street" numLanes="3" shape="50,148.4 0,148.4"/>
    <edge id="B1B0" from="B1" to="B1B0t" type="street" shape="148.4,150 148.4,50"/>
    <edge id="B1B0t" from="B1B0t" to="B0" type="street" numLanes="3" shape="151.6,50 151.6,0"/>
    <edge id="B1B2" from="B1" to="B1B2t" type="street" shape="151.6,150 151.6,250"/>
    <edge id="B1B2t" from="B1B2t" to="B2" type="street" numLanes="3" shape="148.4,250 148.4,300"/>
    <edge id="B1C1" from="B1" to="B1C1t" type="street" shape="150,148.4 250,148.4"/>
    <edge id="B1C1t" from="B1C1t" to="C1" type="street" numLanes="3" shape="250,151.6 300,151.6"/>
    <edge id="B2A2" from="B2" to="B2A2t" type="street" shape="150,301.6 50,301.6"/>
    <edge id="B2A2t" from="B2A2t" to="A2" type="street" numLanes="3" shape="50,298.4 0,298.4"/>
    <edge id="B2B1" from="B2" to="B2B1t" type="street" shape="148.4,300 148.4,200"/>
    <edge id="B2B1t" from="B2B1t" to="B1" type="street" numLanes="3" shape="151.6,200 151.6,150"/>
    <edge id="B2B3" from="B2" to="B2B3t" type="street" shape="151.6,300 151.6,400"/>
    <edge id="B2B3t" from="B2B3t" to="B3" type="street" numLanes="3" shape="148.4,400 148.4,450"/>
    <edge id="B2C2" from="B2" to="B2C2t" type="street" shape="150,298.4 250,298.4"/>
    <edge id="B2C2t" from="B2C2t" to="C2" type="street" numLanes="3" shape="250,301.6 300,301.6"/>
    <edge id="B3A3" from="B3" to="B3A3t" type="street" shape="150,451.6 50,451.6"/>
    <edge id="B3A3t" from="B3A3t" to="A3" type="street" numLanes="3" shape="50,448.4 0,448.4"/>
    <edge id="B3B2" from="B3" to="B3B2t" type="street" shape="148.4,450 148.4,350"/>
    <edge id="B3B2t" from="B3B2t" to="B2" type="street" numLanes="3" shape="151.6,350 151.6,300"/>
    <edge id="B3C3" from="B3" to="B3C3t" type="street" shape="150,448.4 250,448.4"/>
    <edge id="B3C3t" from="B3C3t" to="C3" type="street" numLanes="3" shape="250,451.6 300,451.6"/>
    <edge id="B3NB" from="B3" to="NB" type="street" shape="151.6,450 151.6,550"/>
    <edge id="C0B0" from="C0" to="C0B0t" type="street" shape="300,1.6 200,1.6"/>
    <edge id="C0B0t" from="C0B0t" to="B0" type="street" numLanes="3" shape="200,-1.6 150,-1.6"/>
    <edge id="C0C1" from="C0" to="C0C1t" type="street" shape="301.6,0 301.6,100"/>
    <edge id="C0C1t" from="C0C1t" to="C1" type="street" numLanes="3" shape="298.4,100 298.4,150"/>
    <edge id="C0D0" from="C0" to="C0D0t" type="street" shape="300,-1.6 400,-1.6"/>
    <edge id="C0D0t" from="C0D0t" to="D0" type="street" numLanes="3" shape="400,1.6 450,1.6"/>
    <edge id="C0SC" from="C0" to="SC" type="street" shape="298.4,0 298.4,-100"/>
    <edge id="C1B1" from="C1" to="C1B1t" type="street" shape="300,151.6 200,151.6"/>
    <edge id="C1B1t" from="C1B1t" to="B1" type="street" numLanes="3" shape="200,148.4 150,148.4"/>
    <edge id="C1C0" from="C1" to="C1C0t" type="street" shape="298.4,150 298.4,50"/>
    <edge id="C1C0t" from="C1C0t" to="C0" type="street" numLanes="3" shape="301.6,50 301.6,0"/>
    <edge id="C1C2" from="C1" to="C1C2t" type="street" shape="301.6,150 301.6,250"/>
    <edge id="C1C2t" from="C1C2t" to="C2" type="street" numLanes="3" shape="298.4,250 298.4,300"/>
    <edge id="C1D1" from="C1" to="C1D1t" type="street" shape="300,148.4 400,148.4"/>
    <edge id="C1D1t" from="C1D1t" to="D1" type="street" numLanes="3" shape="400,151.6 450,151.6"/>
    <edge id="C2B2" from="C2" to="C2B2t" type="street" shape="300,301.6 200,301.6"/>
    <edge id="C2B2t" from="C2B2t" to="B2" type="street" numLanes="3" shape="200,298.4 150,298.4"/>
    <edge id="C2C1" from="C2" to="C2C1t" type="street" shape="298.4,300 298.4,200"/>
    <edge id="C2C1t" from="C2C1t" to="C1" type="street" numLanes="3" shape="301.6,200 301.6,150"/>
    <edge id="C2C3" from="C2" to="C2C3t" type="street" shape="301.6,300 301.6,400"/>
    <edge id="C2C3t" from="C2C3t" to="C3" type="street" numLanes="3" shape="298.4,400 298.4,450"/>
    <edge id="C2D2" from="C2" to="C2D2t" type="street" shape="300,298.4 400,298.4"/>
    <edge id="C2D2t" from="C2D2t" to="D2" type="street" numLanes="3" shape="400,301.6 450,301.6"/>
    <edge id="C3B3" from="C3" to="C3B3t" type="street" shape="300,451.6 200,451.6"/>
    <edge id="C3B3t" from="C3B3t" to="B3" type="street" numLanes="3" shape="200,448.4 150,448.4"/>
    <edge id="C3C2" from="C3" to="C3C2t" type="street" shape="298.4,450 298.4,350"/>
    <edge id="C3C2t" from="C3C2t" to="C2" type="street" numLanes="3" shape="301.6,350 301.6,300"/>
    <edge id="C3D3" from="C3" to="C3D3t" type="street" shape="300,448.4 400,448.4"/>
    <edge id="C3D3t" from="C3D3t" to="D3" type="street" numLanes="3" shape="400,451.6 450,451.6"/>
    <edge id="C3NC" from="C3" to="NC" type="street" shape="301.6,450 301.6,550"/>
    <edge id="D0C0" from="D0" to="D0C0t" type="street" shape="450,1.6 350,1.6"/>
    <edge id="D0C0t" from="D0C0t" to="C0" type="street" numLanes="3" shape="350,-1.6 300,-1.6"/>
    <edge id="D0D1" from="D0" to="D0D1t" type="street" shape="451.6,0 451.6,100"/>
    <edge id="D0D1t" from="D0D1t" to="D1" type="street" numLanes="3" shape="448.4,100 448.4,150"/>
    <edge id="D0E0" from="D0" to="E0" type="street" shape="450,-1.6 550,-1.6"/>
    <edge id="D0SD" from="D0" to="SD" type="street" shape="448.4,0 448.4,-100"/>
    <edge id="D1C1" from="D1" to="D1C1t" type="street" shape="450,151.6 350,151.6"/>
    <edge id="D1C1t" from="D1C1t" to="C1" type="street" numLanes="3" shape="350,148.4 300,148.4"/>
    <edge id="D1D0" from="D1" to="D1D0t" type="street" shape="448.4,150 448.4,50"/>
    <edge id="D1D0t" from="D1D0t" to="D0" type="street" numLanes="3" shape="451.6,50 451.6,0"/>
    <edge id="D1D2" from="D1" to="D1D2t" type="street" shape="451.6,150 451.6,250"/>
    <edge id="D1D2t" from="D1D2t" to="D2" type="street" numLanes="3" shape="448.4,250 448.4,300"/>
    <edge id="D1E1" from="D1" to="E1" type="street" shape="450,148.4 550,148.4"/>
    <edge id="D2C2" from="D2" to="D2C2t" type="street" shape="450,301.6 350,301.6"/>
    <edge id="D2C2t" from="D2C2t" to="C2" type="street" numLanes="3" shape="350,298.4 300,298.4"/>
    <edge id="D2D1" from="D2" to="D2D1t" type="street" shape="448.4,300 448.4,200"/>
    <edge id="D2D1t" from="D2D1t" to="D1" type="street" numLanes="3" shape="451.6,200 451.6,150"/>
    <edge id="D2D3" from="D2" to="D2D3t" type="street" shape="451.6,300 451.6,400"/>
    <edge id="D2D3t" from="D2D3t" to="D3" type="street" numLanes="3" shape="448.4,400 448.4,450"/>
    <edge id="D2E2" from="D2" to="E2" type="street" shape="450,298.4 550,298.4"/>
    <edge id="D3C3" from="D3" to="D3C3t" type="street" shape="450,451.6 350,451.6"/>
    <edge id="D3C3t" from="D3C3t" to="C3" type="street" numLanes="3" shape="350,448.4 300,448.4"/>
    <edge id="D3D2" from="D3" to="D3D2t" type="street" shape="448.4,450 448.4,350"/>
    <edge id="D3D2t" from="D3D2t" to="D2" type="street" numLanes="3" shape="451.6,350 451.6,300"/>
    <edge id="D3E3" from="D3" to="E3" type="street" shape="450,448.4 550,448.4"/>
    <edge id="D3ND" from="D3" to="ND" type="street" shape="451.6,450 451.6,550"/>
    <edge id="E0D0" from="E0" to="E0D0t" type="street" shape="550,1.6 500,1.6"/>
    <edge id="E0D0t" from="E0D0t" to="D0" type="street" numLanes="3" shape="500,-1.6 450,-1.6"/>
    <edge id="E1D1" from="E1" to="E1D1t" type="street" shape="550,151.6 500,151.6"/>
    <edge id="E1D1t" from="E1D1t" to="D1" type="street" numLanes="3" shape="500,148.4 450,148.4"/>
    <edge id="E2D2" from="E2" to="E2D2t" type="street" shape="550,301.6 500,301.6"/>
    <edge id="E2D2t" from="E2D2t" to="D2" type="street" numLanes="3" shape="500,298.4 450,298.4"/>
    <edge id="E3D3" from="E3" to="E3D3t" type="street" shape="550,451.6 500,451.6"/>
    <edge id="E3D3t" from="E3D3t" to="D3" type="street" numLanes="3" shape="500,448.4 450,448.4"/>
    <edge id="NAA3" from="NA" to="NAA3t" type="street" shape="-1.6,550 -1.6,500"/>
    <edge id="NAA3t" from="NAA3t" to="A3" type="street" numLanes="3" shape="1.6,500 1.6,450"/>
    <edge id="NBB3" from="NB" to="NBB3t" type="street" shape="148.4,550 148.4,500"/>
    <edge id="NBB3t" from="NBB3t" to="B3" type="street" numLanes="3" shape="151.6,500 151.6,450"/>
    <edge id="NCC3" from="NC" to="NCC3t" type="street" shape="298.4,550 298.4,500"/>
    <edge id="NCC3t" from="NCC3t" to="C3" type="street" numLanes="3" shape="301.6,500 301.6,450"/>
    <edge id="NDD3" from="ND" to="NDD3t" type="street" shape="448.4,550 448.4,500"/>
    <edge id="NDD3t" from="NDD3t" to="D3" type="street" numLanes="3" shape="451.6,500 451.6,450"/>
    <edge id="SAA0" from="SA" to="SAA0t" type="street" shape="1.6,-100 1.6,-50"/>
    <edge id="SAA0t" from="SAA0t" to="A0" type="street" numLanes="3" shape="-1.6,-50 -1.6,0"/>
    <edge id="SBB0" from="SB" to="SBB0t" type="street" shape="151.6,-100 151.6,-50"/>
    <edge id="SBB0t" from="SBB0t" to="B0" type="street" numLanes="3" shape="148.4,-50 148.4,0"/>
    <edge id="SCC0" from="SC" to="SCC0t" type="street" shape="301.6,-100 301.6,-50"/>
    <edge id="SCC0t" from="SCC0t" to="C0" type="street" numLanes="3" shape="298.4,-50 298.4,0"/>
    <edge id="SDD0" from="SD" to="SDD0t" type="street" shape="451.6,-100 451.6,-50"/>
    <edge id="SDD0t" from="SDD0t" to="D0" type="street" numLanes="3" shape="448.4,-50 448.4,0"/>
    <edge id="W0A0" from="W0" to="W0A0t" type="street" shape="-100,-1.6 -50,-1.6"/>
    <edge id="W0A0t" from="W0A0t" to="A0" type="street" numLanes="3" shape="-50,1.6 0,1.6"/>
    <edge id="W1A1" from="W1" to="W1A1t" type="street" shape="-100,148.4 -50,148.4"/>
    <edge id="W1A1t" from="W1A1t" to="A1" type="street" numLanes="3" shape="-50,151.6 0,151.6"/>
    <edge id="W2A2" from="W2" to="W2A2t" type="street" shape="-100,298.4 -50,298.4"/>
    <edge id="W2A2t" from="W2A2t" to="A2" type="street" numLanes="3" shape="-50,301.6 0,301.6"/>
    <edge id="W3A3" from="W3" to="W3A3t" type="street" shape="-100,448.4 -50,448.4"/>
    <edge id="W3A3t" from="W3A3t" to="A3" type="street" numLanes="3" shape="-50,451.6 0,451.6"/>
</edges>
